// read_task_file: the task file schema (docs/task_files.md) from YAML to envs::TaskDescription.

#include "ppos/taskfile/task_file.hpp"

#include <filesystem>
#include <stdexcept>

#include "ppos/taskfile/yaml_fields.hpp"

namespace ppos::taskfile {
namespace {

using envs::ObservationSource;
using envs::QuantityKind;
using envs::RandomisedQuantity;

template <typename Kind>
std::vector<std::string> kind_names(const std::vector<Kind>& kinds) {
  std::vector<std::string> names;
  for (Kind k : kinds) names.push_back(envs::to_string(k));
  return names;
}

const std::vector<ObservationSource> kSources = {ObservationSource::kQpos,
                                                 ObservationSource::kQvel,
                                                 ObservationSource::kSensor,
                                                 ObservationSource::kBodyPosition,
                                                 ObservationSource::kBodyOrientation,
                                                 ObservationSource::kBodyVelocity,
                                                 ObservationSource::kSitePosition,
                                                 ObservationSource::kDifference,
                                                 ObservationSource::kPreviousAction,
                                                 ObservationSource::kContactForces};

const std::vector<QuantityKind> kQuantities = {QuantityKind::kAlive,
                                               QuantityKind::kJointPosition,
                                               QuantityKind::kJointVelocity,
                                               QuantityKind::kForwardVelocity,
                                               QuantityKind::kHeight,
                                               QuantityKind::kUpright,
                                               QuantityKind::kDistance,
                                               QuantityKind::kControlSquared,
                                               QuantityKind::kContactForceSquared};

const std::vector<RandomisedQuantity> kRandomised = {
    RandomisedQuantity::kBodyMass,         RandomisedQuantity::kGeomFriction,
    RandomisedQuantity::kJointDamping,     RandomisedQuantity::kJointArmature,
    RandomisedQuantity::kActuatorGain,     RandomisedQuantity::kGravity,
    RandomisedQuantity::kObservationNoise, RandomisedQuantity::kActionNoise,
    RandomisedQuantity::kActionDelay};

std::vector<std::string> plus(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// The one key of `entry` that names its kind, among `kinds`; an error when none or several.
template <typename Kind>
Kind kind_of(const YamlFile& f, const YAML::Node& entry, const std::string& what,
             const std::vector<Kind>& kinds, YAML::Node* value) {
  int found = 0;
  Kind kind = kinds.front();
  for (Kind k : kinds) {
    const YAML::Node v = entry[envs::to_string(k)];
    if (!v.IsDefined()) continue;
    ++found;
    kind = k;
    *value = v;
  }
  if (found != 1) {
    std::string list;
    for (const std::string& n : kind_names(kinds)) list += (list.empty() ? "" : ", ") + n;
    f.fail(entry, what + ": give exactly one of " + list + (found == 0 ? "" : " (got several)"));
  }
  return kind;
}

class Parser {
 public:
  explicit Parser(const std::string& path) : f_(path) {}

  envs::TaskDescription parse() {
    const YAML::Node& root = f_.root();
    f_.check_map(root, "task file",
                 {"name", "description", "model", "frame_skip", "time_limit", "observation",
                  "action", "reward", "termination", "reset", "randomisation"});
    envs::TaskDescription d;
    d.origin = f_.path();
    d.name = root["name"] ? f_.as_string(root["name"], "name")
                          : std::filesystem::path(f_.path()).stem().string();
    if (root["description"]) f_.as_string(root["description"], "description");
    parse_model(root, d);
    if (root["frame_skip"]) d.frame_skip = f_.as_int(root["frame_skip"], "frame_skip");
    if (d.frame_skip < 1) f_.fail(root["frame_skip"], "frame_skip must be >= 1");
    if (root["time_limit"]) d.time_limit = f_.as_int(root["time_limit"], "time_limit");
    if (d.time_limit < 1) f_.fail(root["time_limit"], "time_limit must be >= 1 (steps)");
    parse_observation(required(root, "observation"), d);
    if (root["action"]) {
      d.actuators = f_.as_names(root["action"], "action");
      d.actuators_origin = f_.where(root["action"]);
    }
    parse_reward(required(root, "reward"), d);
    if (root["termination"]) parse_termination(root["termination"], d);
    if (root["reset"]) parse_reset(root["reset"], d);
    if (root["randomisation"]) parse_randomisation(root["randomisation"], d);
    return d;
  }

 private:
  YAML::Node required(const YAML::Node& map, const std::string& key) const {
    const YAML::Node v = map[key];
    if (!v.IsDefined() || v.IsNull()) f_.fail(map, "'" + key + "' is missing");
    return v;
  }

  void parse_model(const YAML::Node& root, envs::TaskDescription& d) const {
    const YAML::Node node = required(root, "model");
    const std::string model = f_.as_string(node, "model");
    const std::filesystem::path file(model);
    const std::filesystem::path path =
        file.is_absolute() ? file : (std::filesystem::path(f_.path()).parent_path() / file);
    d.model_path = path.lexically_normal().string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(d.model_path, ec)) {
      f_.fail(node, "model '" + model + "' not found (looked at '" + d.model_path +
                        "'; a relative path is taken from the task file's directory)");
    }
  }

  void parse_observation(const YAML::Node& list, envs::TaskDescription& d) const {
    if (!list.IsSequence() || list.size() == 0)
      f_.fail(list, "observation: expected a list of terms");
    const std::vector<std::string> keys =
        plus(kind_names(kSources), {"exclude", "transform", "clip", "scale"});
    for (const YAML::Node& entry : list) {
      f_.check_map(entry, "observation term", keys);
      envs::ObservationTerm t;
      t.origin = f_.where(entry);
      YAML::Node value;
      t.source = kind_of(f_, entry, "observation term", kSources, &value);
      const std::string what = envs::to_string(t.source);
      if (t.source == ObservationSource::kPreviousAction) {
        if (!f_.as_bool(value, what)) f_.fail(value, "previous_action: write true or leave it out");
      } else {
        t.names = f_.as_names(value, what);
        t.origin = f_.where(value);
      }
      if (entry["exclude"]) t.exclude = f_.as_names(entry["exclude"], "exclude", false);
      if (entry["transform"]) {
        const std::string tr = f_.as_string(entry["transform"], "transform");
        if (tr == "cos") {
          t.transform = envs::ObservationTransform::kCos;
        } else if (tr == "sin") {
          t.transform = envs::ObservationTransform::kSin;
        } else {
          f_.fail(entry["transform"], "transform: '" + tr + "' is not cos or sin");
        }
      }
      if (entry["clip"]) {
        const auto [low, high] = f_.as_range(entry["clip"], "clip", true);
        t.clip_low = low;
        t.clip_high = high;
      }
      if (entry["scale"]) t.scale = f_.as_doubles(entry["scale"], "scale");
      d.observation.push_back(std::move(t));
    }
  }

  /// A quantity given by its key in `entry` (other keys: axis, clip).
  envs::Quantity parse_quantity(const YAML::Node& entry, const std::string& what) const {
    envs::Quantity q;
    YAML::Node value;
    q.kind = kind_of(f_, entry, what, kQuantities, &value);
    q.origin = f_.where(value);
    const std::string name = envs::to_string(q.kind);
    if (q.kind == QuantityKind::kAlive) {
      if (!f_.as_bool(value, name)) f_.fail(value, "alive: write true (or leave the term out)");
    } else {
      const bool all_allowed =
          q.kind == QuantityKind::kControlSquared || q.kind == QuantityKind::kContactForceSquared;
      q.names = f_.as_names(value, name, all_allowed);
    }
    if (entry["axis"]) {
      if (q.kind != QuantityKind::kForwardVelocity)
        f_.fail(f_.key_node(entry, "axis"), "axis: only forward_velocity takes an axis");
      const std::string axis = f_.as_string(entry["axis"], "axis");
      if (axis != "x" && axis != "y" && axis != "z")
        f_.fail(entry["axis"], "axis: '" + axis + "' is not x, y or z");
      q.axis = axis[0] - 'x';
    }
    if (entry["clip"]) {
      if (q.kind != QuantityKind::kContactForceSquared)
        f_.fail(f_.key_node(entry, "clip"), "clip: only contact_force_squared takes a clip");
      q.clip = f_.as_double(entry["clip"], "clip");
    }
    if (entry["fused"]) {
      if (q.kind != QuantityKind::kControlSquared)
        f_.fail(f_.key_node(entry, "fused"), "fused: only control_squared takes it");
      q.fused = f_.as_bool(entry["fused"], "fused");
    }
    return q;
  }

  void parse_reward(const YAML::Node& list, envs::TaskDescription& d) const {
    if (!list.IsSequence() || list.size() == 0) f_.fail(list, "reward: expected a list of terms");
    const std::vector<std::string> keys =
        plus(kind_names(kQuantities), {"name", "weight", "before_step", "axis", "clip", "fused"});
    for (const YAML::Node& entry : list) {
      f_.check_map(entry, "reward term", keys);
      envs::RewardTerm t;
      t.origin = f_.where(entry);
      t.quantity = parse_quantity(entry, "reward term");
      t.name =
          entry["name"] ? f_.as_string(entry["name"], "name") : envs::to_string(t.quantity.kind);
      for (const envs::RewardTerm& other : d.reward) {
        if (other.name == t.name) {
          f_.fail(entry, "reward term '" + t.name + "' is given twice (give each a name)");
        }
      }
      if (entry["weight"]) t.weight = f_.as_double(entry["weight"], "weight");
      if (entry["before_step"]) t.before_step = f_.as_bool(entry["before_step"], "before_step");
      d.reward.push_back(std::move(t));
    }
  }

  void parse_termination(const YAML::Node& node, envs::TaskDescription& d) const {
    f_.check_map(node, "termination", {"not_finite", "healthy"});
    if (node["not_finite"])
      d.terminate_when_not_finite = f_.as_bool(node["not_finite"], "not_finite");
    if (!node["healthy"]) return;
    const YAML::Node list = node["healthy"];
    if (!list.IsSequence()) f_.fail(list, "healthy: expected a list of ranges");
    const std::vector<std::string> keys =
        plus(kind_names(kQuantities), {"range", "axis", "clip", "fused"});
    for (const YAML::Node& entry : list) {
      f_.check_map(entry, "healthy range", keys);
      envs::TerminationRange r;
      r.origin = f_.where(entry);
      r.quantity = parse_quantity(entry, "healthy range");
      const auto [low, high] = f_.as_range(required(entry, "range"), "range");
      r.low = low;
      r.high = high;
      d.healthy_ranges.push_back(std::move(r));
    }
  }

  /// One noise entry: {joints: ..., uniform: [lo, hi] | s} or {joints: ..., normal: std}.
  envs::ResetNoise parse_noise(const YAML::Node& entry, const std::string& what) const {
    f_.check_map(entry, what, {"joints", "uniform", "normal"});
    envs::ResetNoise n;
    n.origin = f_.where(entry);
    if (entry["joints"]) {
      n.joints = f_.as_names(entry["joints"], "joints");
      n.origin = f_.where(entry["joints"]);
    }
    if (entry["uniform"].IsDefined() == entry["normal"].IsDefined())
      f_.fail(entry, what + ": give one of uniform and normal");
    if (entry["uniform"]) {
      const auto [low, high] = f_.as_range(entry["uniform"], "uniform", true);
      n.low = low;
      n.high = high;
    } else {
      n.distribution = envs::Distribution::kNormal;
      n.high = f_.as_double(entry["normal"], "normal");
      if (!(n.high >= 0)) f_.fail(entry["normal"], "normal: the std must be >= 0");
    }
    return n;
  }

  std::vector<envs::ResetNoise> parse_noises(const YAML::Node& node,
                                             const std::string& what) const {
    std::vector<envs::ResetNoise> out;
    if (node.IsSequence()) {
      for (const YAML::Node& entry : node) out.push_back(parse_noise(entry, what));
    } else {
      out.push_back(parse_noise(node, what));
    }
    return out;
  }

  void parse_reset(const YAML::Node& node, envs::TaskDescription& d) const {
    f_.check_map(node, "reset", {"qpos", "qvel", "targets"});
    if (node["qpos"]) d.qpos_noise = parse_noises(node["qpos"], "qpos noise");
    if (node["qvel"]) d.qvel_noise = parse_noises(node["qvel"], "qvel noise");
    if (!node["targets"]) return;
    const YAML::Node list = node["targets"];
    if (!list.IsSequence()) f_.fail(list, "targets: expected a list");
    for (const YAML::Node& entry : list) {
      f_.check_map(entry, "target", {"joints", "uniform", "max_norm"});
      envs::TargetSampling t;
      t.joints = f_.as_names(required(entry, "joints"), "joints", false);
      t.origin = f_.where(entry["joints"]);
      const auto [low, high] = f_.as_range(required(entry, "uniform"), "uniform", true);
      t.low = low;
      t.high = high;
      if (entry["max_norm"]) t.max_norm = f_.as_double(entry["max_norm"], "max_norm");
      d.targets.push_back(std::move(t));
    }
  }

  void parse_randomisation(const YAML::Node& list, envs::TaskDescription& d) const {
    if (!list.IsSequence()) f_.fail(list, "randomisation: expected a list of entries");
    const std::vector<std::string> keys =
        plus(kind_names(kRandomised), {"scale", "offset", "shared"});
    for (const YAML::Node& entry : list) {
      f_.check_map(entry, "randomisation entry", keys);
      envs::Randomisation r;
      YAML::Node value;
      r.quantity = kind_of(f_, entry, "randomisation entry", kRandomised, &value);
      r.origin = f_.where(value);
      const std::string what = envs::to_string(r.quantity);
      const bool direct = r.quantity == RandomisedQuantity::kObservationNoise ||
                          r.quantity == RandomisedQuantity::kActionNoise ||
                          r.quantity == RandomisedQuantity::kActionDelay;
      if (direct) {
        for (const char* k : {"scale", "offset", "shared"}) {
          if (entry[k]) f_.fail(f_.key_node(entry, k), what + " takes no " + k + ": [low, high]");
        }
        const auto [low, high] = f_.as_range(value, what, false, true);
        r.low = low;
        r.high = high;
      } else {
        r.names = f_.as_names(value, what);
        if (entry["scale"].IsDefined() == entry["offset"].IsDefined())
          f_.fail(entry, what + ": give one of scale and offset");
        const bool scale = entry["scale"].IsDefined();
        r.perturbation = scale ? envs::Perturbation::kScale : envs::Perturbation::kOffset;
        const auto [low, high] = f_.as_range(scale ? entry["scale"] : entry["offset"],
                                             scale ? "scale" : "offset", false, true);
        r.low = low;
        r.high = high;
        if (entry["shared"]) r.shared = f_.as_bool(entry["shared"], "shared");
      }
      d.randomisation.push_back(std::move(r));
    }
  }

  YamlFile f_;
};

}  // namespace

envs::TaskDescription read_task_file(const std::string& path) {
  return Parser(path).parse();
}

}  // namespace ppos::taskfile
