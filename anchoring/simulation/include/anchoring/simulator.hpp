#pragma once
// A simulator of the paper's dataset (Section 5.1): restaurant-table scenes
// observed by a robot that drives around the table and stops to look at it,
// with a local recogniser whose per-track errors match the paper's baseline
// (Table 7, column Loc), artifacts, localisation error and organized depth
// clouds. See docs/anchoring/simulator.md for the model and every default.
//
// Determinism: every scene draws from its own std::mt19937_64 streams seeded
// from (seed, scene index, purpose); all distributions (uniform, normal,
// choices) are implemented here from the engine's raw 64-bit output, so a seed
// gives the same recordings with any standard library.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "anchoring/camera.hpp"
#include "anchoring/recording.hpp"
#include "anchoring/recording_statistics.hpp"
#include "features/organized_cloud.hpp"
#include "features/oriented_box.hpp"
#include "features/table.hpp"

namespace anchoring {

/// The nine categories of the paper's dataset, in the default recording order.
const std::vector<std::string>& paper_categories();

/// A bad simulator option; the message names the field.
class SimulatorOptionsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The shapes of the simulated tables.
enum class TableShape {
  kMixed,        // rectangles 50 %, squares 15 %, round 15 %, L-shaped 20 % of the scenes
  kRectangular,  // rectangles only (1.2-2.2 m x 0.7-1.0 m)
  kRound,        // round tables only (a 24-gon, radius 0.5-0.65 m)
};

/// Where a table's centre lies in the map.
enum class TablePlacement {
  kBox,       // uniform in [table_min_center, table_max_center], coordinate-wise
  kDistance,  // uniform distance in [table_min_distance, table_max_distance] from the origin, uniform direction
};

/// The order of the categories in the recordings' headers (and so in every
/// confidence vector).
enum class CategoryOrder {
  kPaper,     // paper_categories()
  kPermuted,  // a permutation of it drawn from the seed, the same for every scene of a dataset
};

std::string to_string(TableShape shape);
std::string to_string(TablePlacement placement);
std::string to_string(CategoryOrder order);
/// "mixed", "rectangular", "round"; throws SimulatorOptionsError otherwise.
TableShape parse_table_shape(const std::string& text);
/// "paper" (or "default"), "permuted"; throws SimulatorOptionsError otherwise.
CategoryOrder parse_category_order(const std::string& text);

/// The most objects SimulatorOptions::objects_per_table may ask for.
inline constexpr int kMaxObjectsPerTable = 120;

struct SimulatorOptions {
  // --- dataset ---
  int scenes = 15;         // number of scenes (one recording each)
  std::uint64_t seed = 1;  // all randomness derives from it

  // --- table settings (per scene) ---
  int min_place_settings = 2;  // place settings per table, drawn uniformly
  int max_place_settings = 4;
  double p_dish = 0.95;  // probability that a place setting has each item
  double p_fork = 0.75;
  double p_knife = 0.7;
  double p_spoon = 0.55;
  double p_mug = 0.7;
  double p_sugar_pot = 0.7;  // probability of each shared item in the middle
  double p_milk_pot = 0.6;
  double p_coffee_jug = 0.55;
  double p_table_sign = 0.6;
  double size_variation = 0.1;  // relative spread of object sizes (uniform +-)
  /// Objects on each table: 0 = what the place settings and shared items give
  /// (about 10); N in [1, kMaxObjectsPerTable] = exactly N: the table setting
  /// is cut after its first N objects, or extra objects of drawn categories
  /// are scattered on the free table top until it holds N (generate_scene
  /// throws SimulatorOptionsError when they do not fit on a table).
  int objects_per_table = 0;

  // --- table shape and pose in the map (per scene) ---
  TableShape table_shape = TableShape::kMixed;
  double table_min_yaw = -std::numbers::pi;  // radians: the table's yaw, uniform in [min, max] (equal: fixed)
  double table_max_yaw = std::numbers::pi;
  TablePlacement table_placement = TablePlacement::kBox;
  Eigen::Vector2d table_min_center{2.0, 2.0};  // metres: kBox, the centre's x and y uniform in [min, max]
  Eigen::Vector2d table_max_center{6.0, 6.0};
  double table_min_distance = 3.0;  // metres: kDistance, the centre's distance from the map origin
  double table_max_distance = 8.0;

  // --- robot ---
  int min_stops = 3;  // observation stops per scene, drawn uniformly
  int max_stops = 5;
  double dwell_time = 20.0;    // seconds at each stop (+-20 %)
  double drive_speed = 0.35;   // metres per second between stops
  double min_standoff = 0.55;  // robot base to table edge, metres
  double max_standoff = 0.95;
  double min_camera_height = 1.05;  // metres above the floor
  double max_camera_height = 1.3;
  double pan_amplitude = 0.03;  // radians of slow pan while looking at the table
  double frame_period = 0.5;    // seconds between frames
  /// Each stop's camera looks at the middle of the table setting and stands
  /// back (beyond the drawn standoff) until every object, and the whole table
  /// top when that fits in the depth range, is in the frustum at every pan angle.
  bool whole_table_view = false;

  // --- camera and clouds ---
  /// The sensor (an ASUS Xtion scaled to 160 x 120 pixels); also the
  /// resolution at which visibility and occlusion are decided.
  CameraIntrinsics camera{160, 120, 131.25, 131.25, 79.5, 59.5, 0.5, 3.5};
  int cloud_every = 4;       // write a cloud on every N-th frame; 0 = never
  double depth_noise = 1.0;  // scale of the Kinect-type noise model (0 = none)
  double dropout = 0.01;     // probability that a measured pixel is NaN

  // --- what the recogniser sees and tracks ---
  double min_visible_fraction = 0.5;   // of an object's pixels unoccluded to start a track
  double keep_visible_fraction = 0.3;  // ... to keep it
  int min_visible_pixels = 3;          // at the camera resolution
  double miss_probability = 0.02;      // a tracked object is not reported in a frame

  // --- localisation and segmentation error ---
  double localization_error = 0.12;       // metres: radius of the disc the per-stop translation error is uniform in
  double localization_yaw_error = 0.015;  // radians: the per-stop yaw error is uniform in [-this, this]
  double position_noise = 0.01;           // metres (std dev) per detection
  double size_noise = 0.08;               // relative (std dev) per detection

  // --- local recogniser (Table 7, Loc) ---
  double small_accuracy = 0.46;  // P(a track of a fork/knife/spoon looks like its category)
  double other_accuracy = 0.91;  // the same for the six other categories
  double artifact_rate = 0.05;   // fraction of tracks that are not real objects
  /// In [0, 1]: how much a wrongly recognised track favours its true category
  /// as the second choice. For such a track the true category's score lies
  /// just above the best of the other wrong categories with probability
  /// truth_rank_bias, and is otherwise drawn afresh as the score of one of
  /// the K - 1 wrong categories chosen uniformly; the other scores are left
  /// alone, so they carry no trace of the truth. 0 (neutral) makes its rank
  /// among the wrong categories about uniform, 1 makes it always the second
  /// choice of the track.
  double truth_rank_bias = 0.0;
  CategoryOrder category_order = CategoryOrder::kPaper;

  // --- optional events ---
  int removals = 0;  // objects removed per scene while the robot looks elsewhere
  int fluents = 0;   // objects per scene announced as external fluents at the start

  /// Throws SimulatorOptionsError naming the first bad field.
  void validate() const;
};

/// The recordings' category list for these options (paper_categories(), or
/// its permutation for CategoryOrder::kPermuted).
std::vector<std::string> simulated_categories(const SimulatorOptions& options);

/// One physical object of a simulated scene (true pose; objects never move).
struct SimulatedObject {
  std::string id;    // e.g. "mug_2"
  int category = 0;  // index into paper_categories() (not the header's order)
  features::OrientedBox box;
};

/// A table and what stands on it.
struct SimulatedScene {
  std::string name;  // "scene_01", ...
  features::Table table;
  std::vector<SimulatedObject> objects;
};

/// The table setting of scene `index` (0-based) for these options. Throws
/// SimulatorOptionsError (naming objects_per_table and the scene) when the
/// table has no room for objects_per_table objects.
SimulatedScene generate_scene(const SimulatorOptions& options, int index);

/// Labels of a rendered pixel.
inline constexpr int kPixelNothing = -1;
inline constexpr int kPixelFloor = -2;
inline constexpr int kPixelTable = -3;

/// A ray-cast view of a scene from the true camera pose.
struct DepthRender {
  features::OrganizedCloud cloud;   // camera frame, noise-free, NaN outside the depth range
  std::vector<int> labels;          // per pixel: object index, kPixelFloor, kPixelTable or kPixelNothing
  std::vector<int> visible_pixels;  // per object: pixels where it is the first surface hit
  std::vector<int> full_pixels;     // per object: pixels it would cover if nothing occluded it
};

/// Ray-casts the table top (polygon at its height), the floor (z = 0) and the
/// objects whose `active` flag is set (all when `active` is empty) through
/// every pixel. Points nearer than min_depth or farther than max_depth are NaN
/// and count for no object.
DepthRender render_depth(const SimulatedScene& scene, const std::vector<bool>& active, const CameraIntrinsics& camera,
                         const CameraPose& true_pose);

/// Receives the recording's items in file order; `cloud` is set on frames
/// that carry one.
using RecordingSink = std::function<void(const RecordingItem& item, const features::OrganizedCloud* cloud)>;

/// What the simulator knows beyond the recording, for tests and evaluation.
struct SimulatedRecording {
  RecordingHeader header;
  SimulatedScene scene;
  RecordingSummary summary;         // statistics of the emitted items
  double max_position_error = 0.0;  // largest |reported - true| box centre, metres
  /// Per track id of a real object: the category the track looks like to the
  /// recogniser (its persistent top class), one of the header's.
  std::map<std::int64_t, std::string> apparent_category;
};

/// Simulates scene `index` and passes every item to `sink`.
SimulatedRecording simulate_scene(const SimulatorOptions& options, int index, const RecordingSink& sink);

/// Progress of simulate_dataset: scene just finished (1-based) of total.
using SimulationProgress = std::function<void(int done, int total, const SimulatedRecording& scene)>;

/// The file simulate_dataset writes at the top of its output directory: the
/// options and the scenes, and the mark of a simulator output.
inline constexpr const char* kSimulationManifest = "simulation.json";

/// An output directory the simulator refuses to write to or to clear.
class SimulationOutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What simulate_dataset does with an output directory that is not empty.
enum class ExistingOutput {
  kRefuse,           // throw SimulationOutputError
  kReplacePrevious,  // a previous simulator output is removed first; anything else is refused
};

/// Makes `out` ready for simulate_dataset: creates it when missing and leaves
/// an empty directory as it is. A non-empty directory is refused with
/// kRefuse. With kReplacePrevious it must hold only what the simulator
/// writes: simulation.json (with the simulator's format mark), directories
/// scene_* that hold recording.jsonl (and only that, clouds/*.pcd and the
/// writers' temporary files); those are removed. Anything else, or a
/// directory without the manifest, is refused and nothing is removed.
void prepare_simulation_output(const std::filesystem::path& out, ExistingOutput existing);

/// The whole dataset: prepare_simulation_output(out, existing), then
/// out/simulation.json and one recording directory per scene, `out/scene_01`,
/// ... (each written atomically). Returns the merged statistics of all scenes.
RecordingSummary simulate_dataset(const SimulatorOptions& options, const std::filesystem::path& out,
                                  const SimulationProgress& progress = {},
                                  ExistingOutput existing = ExistingOutput::kRefuse);

}  // namespace anchoring
