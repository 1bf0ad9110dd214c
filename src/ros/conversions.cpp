#include "unik_search/ros/conversions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace unik::node {

geometry_msgs::Pose planarPose(double x_m, double y_m, double yaw_rad) {
  geometry_msgs::Pose pose;
  pose.position.x = x_m;
  pose.position.y = y_m;
  pose.position.z = 0.0;
  pose.orientation.x = 0.0;
  pose.orientation.y = 0.0;
  pose.orientation.z = std::sin(yaw_rad / 2.0);
  pose.orientation.w = std::cos(yaw_rad / 2.0);
  return pose;
}

double yawOf(const geometry_msgs::Pose& pose) {
  const auto& q = pose.orientation;
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

bool toMessage(const unik::GridGeometry& grid, unik_search::GridGeometry* msg) {
  if (!grid.validate().empty()) return false;
  msg->width = grid.width;
  msg->height = grid.height;
  msg->cell_size = grid.cell_size_m;
  return true;
}

bool fromMessage(const unik_search::GridGeometry& msg, unik::GridGeometry* grid) {
  unik::GridGeometry out;
  out.width = msg.width;
  out.height = msg.height;
  out.cell_size_m = msg.cell_size;
  if (!out.validate().empty()) return false;
  *grid = out;
  return true;
}

bool toMessage(const unik::SensingAction& action, const unik::GridGeometry& grid,
               unik_search::SensingAction* msg) {
  const auto heading = unik::headingFromInt(static_cast<int>(action.heading));
  if (!grid.containsIndex(action.cell) || !heading) return false;
  msg->cell = action.cell;
  msg->heading = static_cast<uint8_t>(*heading);
  const Eigen::Vector2d centre = grid.cellCenterMeters(action.cell);
  msg->pose = planarPose(centre.x(), centre.y(), unik::headingYaw(*heading));
  return true;
}

bool fromMessage(const unik_search::SensingAction& msg, unik::SensingAction* action) {
  action->cell = msg.cell;
  // Heading's underlying type is int: any uint8 is representable and
  // validateMeasurement reports values outside 0..3.
  action->heading = static_cast<unik::Heading>(msg.heading);
  return true;
}

bool toMessage(const unik::Measurement& measurement, const unik::GridGeometry& grid,
               unik_search::Measurement* msg) {
  if (!toMessage(measurement.action, grid, &msg->action)) return false;
  msg->robot_id = measurement.agent_id;
  msg->boot_epoch = 0;
  msg->sequence = measurement.sequence;
  msg->cells.assign(measurement.cells.begin(), measurement.cells.end());
  msg->y = measurement.y;
  msg->ranges = measurement.ranges;
  msg->visibility = measurement.visibility;
  return true;
}

bool fromMessage(const unik_search::Measurement& msg, unik::Measurement* measurement) {
  measurement->agent_id = msg.robot_id;
  measurement->sequence = msg.sequence;
  fromMessage(msg.action, &measurement->action);
  measurement->cells.assign(msg.cells.begin(), msg.cells.end());
  measurement->y = msg.y;
  measurement->ranges = msg.ranges;
  measurement->visibility = msg.visibility;  // as sent: validateMeasurement judges it
  return true;
}

bool toMessage(const BeliefState& belief, unik_search::Belief* msg) {
  const int cells = belief.grid.cellCount();
  if (!toMessage(belief.grid, &msg->grid) || belief.mean.size() != cells ||
      belief.variance.size() != cells) {
    return false;
  }
  msg->robot_id = belief.robot_id;
  msg->method = belief.method;
  msg->mean.assign(belief.mean.data(), belief.mean.data() + cells);
  msg->variance.assign(belief.variance.data(), belief.variance.data() + cells);
  msg->support.assign(belief.support.begin(), belief.support.end());
  msg->measurements_per_robot = belief.measurements_per_robot;
  msg->measurements_integrated = belief.measurementsIntegrated();
  msg->robots_heard = belief.robotsHeard();
  msg->probability_done = belief.probability_done;
  msg->declared = belief.declared;
  msg->measurements_at_declaration = belief.measurements_at_declaration;
  return true;
}

namespace {
bool failWith(std::string* error, const std::string& text) {
  if (error) *error = text;
  return false;
}
}  // namespace

bool fromMessage(const unik_search::Belief& msg, BeliefState* belief, std::string* error) {
  BeliefState out;
  if (!fromMessage(msg.grid, &out.grid)) {
    return failWith(error, "invalid grid " + std::to_string(msg.grid.width) + "x" +
                               std::to_string(msg.grid.height) + " of " +
                               std::to_string(msg.grid.cell_size) + " m cells");
  }
  const size_t cells = static_cast<size_t>(out.grid.cellCount());
  if (msg.mean.size() != cells || msg.variance.size() != cells) {
    return failWith(error, "mean/variance have " + std::to_string(msg.mean.size()) + "/" +
                               std::to_string(msg.variance.size()) + " entries, the grid " +
                               std::to_string(cells) + " cells");
  }
  for (size_t i = 0; i < msg.support.size(); ++i) {
    if (!out.grid.containsIndex(msg.support[i])) {
      return failWith(error, "support cell " + std::to_string(msg.support[i]) + " is off the grid");
    }
    if (i > 0 && msg.support[i] <= msg.support[i - 1]) {
      return failWith(error, "support is not sorted and unique");
    }
  }
  out.robot_id = msg.robot_id;
  out.method = msg.method;
  out.mean = Eigen::Map<const Eigen::VectorXd>(msg.mean.data(), static_cast<Eigen::Index>(cells));
  out.variance =
      Eigen::Map<const Eigen::VectorXd>(msg.variance.data(), static_cast<Eigen::Index>(cells));
  out.support.assign(msg.support.begin(), msg.support.end());
  out.measurements_per_robot = msg.measurements_per_robot;
  uint64_t total = 0;
  for (uint32_t n : msg.measurements_per_robot) total += n;
  if (total != msg.measurements_integrated) {
    return failWith(error, "measurements_integrated = " + std::to_string(msg.measurements_integrated) +
                               " but measurements_per_robot adds up to " + std::to_string(total));
  }
  if (out.robotsHeard() != msg.robots_heard) {
    return failWith(error, "robots_heard = " + std::to_string(msg.robots_heard) + " but " +
                               std::to_string(out.robotsHeard()) + " robots have measurements");
  }
  // NaN: the method cannot say; else a probability.
  if (!std::isnan(msg.probability_done) && !(msg.probability_done >= 0.0 && msg.probability_done <= 1.0)) {
    return failWith(error, "probability_done = " + std::to_string(msg.probability_done) + " is not in [0, 1]");
  }
  if (msg.declared != (msg.measurements_at_declaration > 0) ||
      msg.measurements_at_declaration > msg.measurements_integrated) {
    return failWith(error, "declared = " + std::to_string(msg.declared) + " with measurements_at_declaration = " +
                               std::to_string(msg.measurements_at_declaration) + " of " +
                               std::to_string(msg.measurements_integrated) + " integrated");
  }
  out.probability_done = msg.probability_done;
  out.declared = msg.declared;
  out.measurements_at_declaration = msg.measurements_at_declaration;
  *belief = std::move(out);
  return true;
}

bool toMessage(const unik::World& world, const std::vector<int>& robot_start_cells,
               unik_search::GroundTruth* msg) {
  if (!toMessage(world.grid, &msg->grid)) return false;
  for (int cell : world.targets) {
    if (!world.grid.containsIndex(cell)) return false;
  }
  for (int cell : robot_start_cells) {
    if (!world.grid.containsIndex(cell)) return false;
  }
  msg->targets.assign(world.targets.begin(), world.targets.end());
  msg->robot_start_cells.assign(robot_start_cells.begin(), robot_start_cells.end());
  return true;
}

bool fromMessage(const unik_search::GroundTruth& msg, unik::World* world,
                 std::vector<int>* robot_start_cells) {
  unik::GridGeometry grid;
  if (!fromMessage(msg.grid, &grid)) return false;
  for (int cell : msg.robot_start_cells) {
    if (!grid.containsIndex(cell)) return false;
  }
  try {
    *world = unik::World::fromTargets(grid, std::vector<int>(msg.targets.begin(), msg.targets.end()));
  } catch (const std::invalid_argument&) {
    return false;
  }
  robot_start_cells->assign(msg.robot_start_cells.begin(), msg.robot_start_cells.end());
  return true;
}

bool toOccupancyGrid(const BeliefState& belief, nav_msgs::OccupancyGrid* msg, int lo, int hi) {
  const unik::GridGeometry& grid = belief.grid;
  if (!grid.validate().empty() || belief.mean.size() != grid.cellCount()) return false;
  if (lo < 0 || hi > 100 || lo >= hi) return false;
  msg->info.resolution = static_cast<float>(grid.cell_size_m);
  msg->info.width = static_cast<uint32_t>(grid.width);
  msg->info.height = static_cast<uint32_t>(grid.height);
  msg->info.origin = planarPose(0.0, 0.0, 0.0);
  // OccupancyGrid is row-major from the origin with x fastest, like the grid.
  msg->data.resize(static_cast<size_t>(grid.cellCount()));
  for (int i = 0; i < grid.cellCount(); ++i) {
    const double m = belief.mean[i];
    const double clipped = std::isfinite(m) ? std::clamp(m, 0.0, 1.0) : 0.0;
    msg->data[i] = static_cast<int8_t>(lo + std::lround((hi - lo) * clipped));
  }
  return true;
}

bool fromMessage(const nav_msgs::OccupancyGrid& msg, unik::OccupancyMap* map, std::string* error) {
  const auto& q = msg.info.origin.orientation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3 || std::abs(q.x) > 1e-3 || std::abs(q.y) > 1e-3) {
    *error = "the occupancy grid's origin orientation is not a unit quaternion about z";
    return false;
  }
  if (msg.info.width > static_cast<uint32_t>(std::numeric_limits<int>::max()) ||
      msg.info.height > static_cast<uint32_t>(std::numeric_limits<int>::max())) {
    *error = "the occupancy grid is too large";
    return false;
  }
  map->width = static_cast<int>(msg.info.width);
  map->height = static_cast<int>(msg.info.height);
  map->resolution_m = msg.info.resolution;
  map->origin_x_m = msg.info.origin.position.x;
  map->origin_y_m = msg.info.origin.position.y;
  map->origin_yaw_rad = yawOf(msg.info.origin);
  map->data = msg.data;
  return true;
}

unik::MeasurementRecord toRecord(const unik_search::Measurement& msg) {
  unik::MeasurementRecord record;
  fromMessage(msg, &record.measurement);
  record.boot_epoch = static_cast<int64_t>(msg.boot_epoch);
  record.sender_utime = static_cast<int64_t>(msg.header.stamp.toNSec() / 1000);
  record.packet = msg.signed_packet;
  return record;
}

bool toMessage(const unik::MeasurementRecord& record, const unik::GridGeometry& grid,
               unik_search::Measurement* msg) {
  if (!toMessage(record.measurement, grid, msg)) return false;
  msg->boot_epoch = static_cast<uint64_t>(record.boot_epoch);
  if (record.sender_utime > 0) msg->header.stamp.fromNSec(static_cast<uint64_t>(record.sender_utime) * 1000);
  return true;
}

}  // namespace unik::node
