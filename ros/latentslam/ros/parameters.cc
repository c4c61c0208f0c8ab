#include "latentslam/ros/parameters.h"

#include <cmath>
#include <map>
#include <sstream>

#include <xmlrpcpp/XmlRpcValue.h>

#include "latentslam/util/errors.h"

namespace lslam::ros1 {
namespace {

// A parameter value as config text (JSON literals).
std::string Text(XmlRpc::XmlRpcValue& v, const std::string& name) {
  std::ostringstream s;
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return bool(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(int(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      s.precision(17);
      s << double(v);
      return s.str();
    case XmlRpc::XmlRpcValue::TypeString:
      return std::string(v);
    default:
      throw ConfigError("ROS parameter " + name + ": only booleans, numbers and strings override the config");
  }
}

}  // namespace

NodeParameters ReadNodeParameters(const ::ros::NodeHandle& pnh) {
  NodeParameters p;
  const std::map<std::string, std::string*> strings = {{"config", &p.config},
                                                       {"model", &p.model},
                                                       {"view_cells", &p.view_cells},
                                                       {"out", &p.out},
                                                       {"load_map", &p.load_map},
                                                       {"save_every", &p.save_every},
                                                       {"image_topic", &p.image_topic},
                                                       {"odom_topic", &p.odom_topic},
                                                       {"commands_topic", &p.commands_topic},
                                                       {"map_frame", &p.map_frame},
                                                       {"odom_frame", &p.odom_frame}};
  const std::map<std::string, double*> numbers = {{"sync_tolerance", &p.sync_tolerance_s},
                                                  {"markers_period", &p.markers_period_s},
                                                  {"queue", &p.queue_s},
                                                  {"image_rate", &p.image_rate_hz},
                                                  {"odom_rate", &p.odom_rate_hz}};
  const std::string prefix = pnh.getNamespace() + "/";
  std::vector<std::string> names;
  pnh.getParamNames(names);
  for (const std::string& full : names) {
    if (full.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string name = full.substr(prefix.size());
    XmlRpc::XmlRpcValue v;
    pnh.getParam(name, v);
    const auto wrong = [&](const char* type) { return ConfigError("ROS parameter " + full + ": must be " + type); };
    if (const auto s = strings.find(name); s != strings.end()) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeString) throw wrong("a string");
      *s->second = std::string(v);
    } else if (const auto n = numbers.find(name); n != numbers.end()) {
      if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
        *n->second = double(v);
      else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
        *n->second = int(v);
      else
        throw wrong("a number");
    } else if (name == "compressed") {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean) throw wrong("true or false");
      p.compressed = bool(v);
    } else {
      std::string key = name;
      for (char& c : key) c = c == '/' ? '.' : c;
      p.overrides.push_back(key + "=" + Text(v, full));
    }
  }
  // Rates and spans a queue is sized by must be positive; a tolerance may be 0 (exact stamps).
  const std::pair<const char*, double> positive[] = {
      {"queue", p.queue_s}, {"image_rate", p.image_rate_hz}, {"odom_rate", p.odom_rate_hz}};
  for (const auto& [name, v] : positive) {
    if (!(std::isfinite(v) && v > 0))
      throw ConfigError("ROS parameter " + prefix + name + ": must be a positive number");
  }
  if (!(std::isfinite(p.sync_tolerance_s) && p.sync_tolerance_s >= 0)) {
    throw ConfigError("ROS parameter " + prefix + "sync_tolerance: must be a number >= 0");
  }
  return p;
}

}  // namespace lslam::ros1
