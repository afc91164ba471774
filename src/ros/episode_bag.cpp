#include "ppos/ros/episode_bag.hpp"

#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include <filesystem>
#include <stdexcept>

#include "ppos/EnvState.h"
#include "ppos/ros/body_transforms.hpp"
#include "ppos/ros/message_conversion.hpp"
#include "ppos/ros/robot_markers.hpp"

namespace ppos::nodes {

EpisodeBagWriter::EpisodeBagWriter(const std::string& path, const mjModel* model,
                                   const std::string& frame_prefix)
    : path_(path), time_(1.0), frames_(body_frame_names(model, frame_prefix)) {
  bag_.open(path_, rosbag::bagmode::Write);  // throws naming it
  // The geometry once per bag, latched on replay (rosbag play), for RViz. A given connection
  // header replaces rosbag's own, so it carries the type fields too.
  using Markers = visualization_msgs::MarkerArray;
  const auto latched = boost::make_shared<ros::M_string>(
      ros::M_string{{"latching", "1"},
                    {"callerid", kTrainerNode},
                    {"topic", kEpisodeMarkersTopic},
                    {"type", ros::message_traits::datatype<Markers>()},
                    {"md5sum", ros::message_traits::md5sum<Markers>()},
                    {"message_definition", ros::message_traits::definition<Markers>()}});
  bag_.write(kEpisodeMarkersTopic, time_, robot_markers(model, frames_, kEpisodeWorldFrame, "eval"),
             latched);
}

EpisodeBagWriter::~EpisodeBagWriter() {
  close();
}

void EpisodeBagWriter::write(const training::EpisodeRecording& episode) {
  for (const training::RecordedStep& s : episode.steps) {
    const ros::Time stamp = time_ + ros::Duration(s.t * episode.dt);
    bag_.write(kEpisodeObservationTopic, stamp, recorded_observation(s, episode.task, stamp));
    if (!s.action.empty()) bag_.write(kEpisodeActionTopic, stamp, recorded_action(s, stamp));
    if (s.has_state) {
      // Body poses of the state reached (on the last step the pool has reset the env already).
      tf2_msgs::TFMessage tf;
      append_body_transforms(s.xpos.data(), s.xquat.data(), frames_, kEpisodeWorldFrame, stamp,
                             tf.transforms);
      bag_.write(kEpisodeTfTopic, stamp, tf);
      // The full state reached, for an exact replay (ppos_render).
      bag_.write(kEpisodeStateTopic, stamp, recorded_state(s, episode.task, stamp));
    } else {
      time_ = stamp + ros::Duration(1.0);  // a pause between recorded episodes
    }
  }
}

void EpisodeBagWriter::close() {
  if (bag_.isOpen()) bag_.close();
}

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
    rosbag::View observations(bag, rosbag::TopicQuery(kEpisodeObservationTopic));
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
