#include "ppos/ros/episode_bag.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <filesystem>
#include <stdexcept>

#include "ppos/EnvState.h"

namespace ppos::nodes {

std::vector<render::RecordedEpisode> read_episode_bag(const std::string& path,
                                                      const std::string& label) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("episode bag '" + path + "': " + e.what());
  }
  const std::string name = label.empty() ? std::filesystem::path(path).stem().string() : label;
  std::vector<render::RecordedEpisode> episodes;
  rosbag::View states(bag, rosbag::TopicQuery(kEpisodeStateTopic));
  for (const rosbag::MessageInstance& m : states) {
    const EnvState::ConstPtr s = m.instantiate<EnvState>();
    if (!s) continue;
    if (s->step == 0 || episodes.empty()) {
      render::RecordedEpisode e;
      e.task = s->task;
      e.label = name;
      episodes.push_back(std::move(e));
    }
    episodes.back().qpos.push_back(s->qpos);
    episodes.back().qvel.push_back(s->qvel);
  }
  if (episodes.empty()) {
    rosbag::View observations(bag, rosbag::TopicQuery("/ppos_eval/observations"));
    if (observations.size() > 0) {
      throw std::runtime_error("episode bag '" + path + "' has " +
                               std::to_string(observations.size()) +
                               " episode observations but no states on " + kEpisodeStateTopic +
                               " (recorded by an older ppos): it cannot be replayed exactly; "
                               "record it again with record_episodes:=true");
    }
    throw std::runtime_error("episode bag '" + path + "' holds no recorded test episode (no " +
                             kEpisodeStateTopic +
                             "): give the BAG_episodes.bag of a run trained with "
                             "record_episodes:=true");
  }
  return episodes;
}

}  // namespace ppos::nodes
