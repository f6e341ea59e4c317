#include "handoff/export_format_detail.hpp"

#include "problems/errors.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace symdock::export_detail {

namespace {

struct Ros2Time {
  std::int64_t sec = 0;
  std::int64_t nanosec = 0;
};
Ros2Time ros2Time(double t) {
  const auto ns = static_cast<std::int64_t>(std::llround(t * 1e9));
  return {ns / 1000000000, ns % 1000000000};
}

std::uint32_t ros2ContentCrc(const std::vector<Ros2Time>& times, const SampleTable& tab) {
  std::vector<double> v;
  for (int r = 0; r < tab.rows(); ++r) {
    v.push_back(static_cast<double>(times[static_cast<std::size_t>(r)].sec));
    v.push_back(static_cast<double>(times[static_cast<std::size_t>(r)].nanosec));
    for (int c = 1; c <= 4 * tab.joints; ++c) v.push_back(tab.at(r, c));
  }
  return crc32Doubles(v);
}

}  // namespace

std::string renderRos2(Json meta, const SampleTable& tab) {
  std::vector<Ros2Time> times;
  for (int r = 0; r < tab.rows(); ++r) times.push_back(ros2Time(tab.at(r, 0)));
  meta["content_crc32"] = crcHex(ros2ContentCrc(times, tab));
  meta["content_crc32_covers"] = "per point: time_from_start sec, nanosec, positions, velocities, accelerations, effort (float64 LE)";
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "header" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "stamp" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "sec" << YAML::Value << 0
      << YAML::Key << "nanosec" << YAML::Value << 0 << YAML::EndMap;
  out << YAML::Key << "frame_id" << YAML::Value << "symdock_inertial" << YAML::EndMap;
  out << YAML::Key << "joint_names" << YAML::Value << YAML::Flow << jointNames(tab.joints);
  out << YAML::Key << "points" << YAML::Value << YAML::BeginSeq;
  const char* keys[4] = {"positions", "velocities", "accelerations", "effort"};
  for (int r = 0; r < tab.rows(); ++r) {
    out << YAML::BeginMap;
    for (int b = 0; b < 4; ++b) {
      std::vector<double> v;
      for (int j = 0; j < tab.joints; ++j) v.push_back(tab.at(r, 1 + b * tab.joints + j));
      out << YAML::Key << keys[b] << YAML::Value << YAML::Flow << v;
    }
    out << YAML::Key << "time_from_start" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "sec"
        << YAML::Value << times[static_cast<std::size_t>(r)].sec << YAML::Key << "nanosec" << YAML::Value
        << times[static_cast<std::size_t>(r)].nanosec << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw InternalError(fmt::format("internal error: yaml-cpp: {}", out.GetLastError()));
  return std::string(kRos2MetaPrefix) + meta.dump() + "\n# trajectory_msgs/msg/JointTrajectory\n" + out.c_str() + "\n";
}

ExportFile readRos2(const std::string& path, const std::string& bytes) {
  ExportFile f;
  f.format = "ros2";
  const std::string first = bytes.substr(0, bytes.find('\n'));
  f.meta = parseMetaJson(path, first.substr(std::string(kRos2MetaPrefix).size()));
  const auto [J, rows] = metaSizes(path, f.meta);
  f.table = emptyTable(J);
  std::vector<Ros2Time> times;
  try {
    const YAML::Node root = YAML::Load(bytes);
    const YAML::Node names = root["joint_names"];
    if (!names || !names.IsSequence() || names.as<std::vector<std::string>>() != jointNames(J)) {
      corrupt(path, "joint_names are not the metadata's");
    }
    const YAML::Node points = root["points"];
    if (!points || !points.IsSequence()) corrupt(path, "no points");
    const char* keys[4] = {"positions", "velocities", "accelerations", "effort"};
    for (std::size_t i = 0; i < points.size(); ++i) {
      const YAML::Node p = points[i];
      Ros2Time t{p["time_from_start"]["sec"].as<std::int64_t>(), p["time_from_start"]["nanosec"].as<std::int64_t>()};
      if (t.nanosec < 0 || t.nanosec >= 1000000000) corrupt(path, fmt::format("points[{}].time_from_start.nanosec out of range", i));
      times.push_back(t);
      f.table.data.push_back(static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec));
      for (int b = 0; b < 4; ++b) {
        const std::vector<double> v = p[keys[b]].as<std::vector<double>>();
        if (static_cast<int>(v.size()) != J) corrupt(path, fmt::format("points[{}].{}: {} values, expected {}", i, keys[b], v.size(), J));
        for (double x : v) {
          if (!std::isfinite(x)) corrupt(path, fmt::format("points[{}].{}: not finite", i, keys[b]));
          f.table.data.push_back(x);
        }
      }
      for (int k = 0; k < 4; ++k) f.table.data.push_back(0.0);  // end A and base: not in this format
    }
  } catch (const YAML::Exception& e) {
    corrupt(path, fmt::format("YAML: {}", e.what()));
  }
  f.content_crc = ros2ContentCrc(times, f.table);
  f.content_crc_key = "content_crc32";
  return f;
}


}  // namespace symdock::export_detail
