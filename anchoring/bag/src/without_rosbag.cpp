// Built instead of the ROS parts with -DCA_WITH_ROSBAG=OFF (or without the
// ROS packages): every bag function reports that the support was left out.
#include "anchoring/bag/bag_export.hpp"
#include "anchoring/bag/bag_import.hpp"
#include "anchoring/bag/marker_observer.hpp"

namespace anchoring::bag {

bool built_with_rosbag() { return false; }

ImportSummary import_bag(const std::filesystem::path&, const std::filesystem::path&, const ImportOptions&) {
  throw BagError(without_rosbag_message());
}

ExportSummary export_bag(const std::filesystem::path&, const std::filesystem::path&, const ExportOptions&) {
  throw BagError(without_rosbag_message());
}

struct MarkerBagObserver::Impl {};
MarkerBagObserver::MarkerBagObserver(const std::filesystem::path&, std::vector<std::string>,
                                     std::optional<CameraIntrinsics>, MarkerBagOptions) {
  throw BagError(without_rosbag_message());
}
MarkerBagObserver::~MarkerBagObserver() = default;
void MarkerBagObserver::on_frame(std::int64_t, const Frame&, const FrameResult&, const AnchoringSystem&) {}
void MarkerBagObserver::close() {}
std::int64_t MarkerBagObserver::messages() const { return 0; }

}  // namespace anchoring::bag
