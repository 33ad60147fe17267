// Flags shared by several subcommands: Algorithm 2's parameters (`run`,
// `evaluate`) and the CRF training objective (`train`, `evaluate`).
#include "commands.hpp"
#include "flag_checks.hpp"

namespace anchoring_app {

void add_removal_flags(CLI::App& cmd, anchoring::AnchoringOptions& o) {
  cmd.add_option("--min-points", o.removed_object.min_points, "Algorithm 2 point threshold n")->capture_default_str();
  cmd.add_option("--min-fraction", o.removed_object.min_fraction,
                 "Cap n at this fraction of the box's projected area (pixels)")
      ->capture_default_str();
  cmd.add_option("--inside-margin", o.removed_object.inside_margin, "Algorithm 2 margin inside the box faces (m)")
      ->capture_default_str();
  cmd.add_option("--removal-confirmations", o.removal_confirmations,
                 "Consecutive empty views of an untracked anchor before Destroy")
      ->capture_default_str();
}

void add_world_model_flags(CLI::App& cmd, anchoring::AnchoringOptions& o) {
  cmd.add_option("--lose-after-missed-frames", o.lose_after_missed_frames,
                 "Frames a track id may be missing before its anchor is lost (1 = the paper: at once)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_flag("--no-returning-track-ids{false}", o.reacquire_returning_track_ids,
               "Re-associate a track id that comes back after Lose through the similarity, as a new one");
  cmd.add_flag("--no-negative-evidence{false}", o.negative_evidence.enabled,
               "Never lose or destroy an anchor because its box is seen empty on frames without a cloud");
  cmd.add_option("--lose-after-unseen-views", o.negative_evidence.lose_after_views,
                 "Negative evidence: views of an empty box before a tracked anchor is lost")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_option("--destroy-after-unseen-views", o.negative_evidence.destroy_after_views,
                 "Negative evidence: views of an empty box before an untracked anchor is destroyed")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd.add_flag("--no-merge{false}", o.merge.enabled, "Never merge duplicate anchors");
  cmd.add_option("--merge-distance", o.merge.max_distance, "Merging: largest horizontal centroid distance (m)")
      ->capture_default_str()
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--merge-similarity", o.merge.max_similarity, "Merging: s(x, a) must be below this (negative = same)")
      ->capture_default_str();
}

void add_crf_objective_flags(CLI::App& cmd, CrfObjectiveFlags& flags, pgm::PseudoLikelihoodOptions& objective) {
  cmd.add_option("--unary-mode", flags.unary_mode,
                 "How confidences enter the unary: confidence_scaled (Eq. 7), confidence_prior, linear")
      ->capture_default_str();
  cmd.add_option("--crf-graphs", flags.crf_graphs,
                 "CRF training graphs: pipeline (built by the system itself), perfect (perfect association) or both")
      ->capture_default_str()
      ->check(CLI::IsMember({"pipeline", "perfect", "both"}));
  cmd.add_option("--l2-node", objective.l2_node, "L2 strength on unary weights")
      ->capture_default_str()
      ->check(flag_checks::finite_non_negative());
  cmd.add_option("--l2-edge", objective.l2_edge, "L2 strength on pairwise weights")
      ->capture_default_str()
      ->check(flag_checks::finite_non_negative());
}

}  // namespace anchoring_app
