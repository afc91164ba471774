#include "ppos/ros/trainer_node.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "ppos/ros/body_transforms.hpp"
#include "ppos/ros/diagnostic_conversion.hpp"
#include "ppos/ros/get_action_service.hpp"
#include "ppos/ros/launch_end.hpp"
#include "ppos/ros/message_conversion.hpp"
#include "ppos/ros/parameters.hpp"
#include "ppos/training/checkpoint_path.hpp"

namespace ppos::nodes {

namespace {

/// The run's log lines as ROS log messages.
void ros_log(training::LogLevel level, const std::string& line) {
  if (level == training::LogLevel::kInfo) ROS_INFO("%s", line.c_str());
  if (level == training::LogLevel::kWarn) ROS_WARN("%s", line.c_str());
  if (level == training::LogLevel::kError) ROS_ERROR("%s", line.c_str());
}

/// Seconds the trainer waits for its simulators to end after telling them the run is over.
constexpr double kSimulatorsEndSeconds = 10.0;

}  // namespace

TrainerNode::TrainerNode(ros::NodeHandle nh, ros::NodeHandle pnh, LockstepThread lockstep_thread)
    : nh_(nh), pnh_(pnh), lockstep_thread_(lockstep_thread), updater_(nh, pnh, pnh.getNamespace()) {
  service_nh_ = pnh_;
  service_nh_.setCallbackQueue(&service_queue_);
  // Every parameter is checked before waiting for the simulator, so that a mistake stops the
  // launch at once: a misspelled key would otherwise be ignored.
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  std::set<std::string> known = training::TrainerSettings::keys(training::kNodeParameter);
  for (const std::string& key : core::PpoConfig::keys()) known.insert(key);
  check_known_parameters(pnh_.getNamespace(), names, known);
  lockstep_cpu_ = lockstep_cpu_parameter(pnh_);  // a CPU this machine lacks fails now
  settings_ = read_trainer_settings(pnh_);
  const training::SettingNames naming = parameter_names(pnh_);
  if (!settings_.checkpoint.empty()) {  // the whole run goes there: fail now, not at the end
    check_writable_file(settings_.checkpoint, naming.what("checkpoint"));
  }
  // Each simulator's env_info is polled on its own thread until it answers: training starts
  // with the first that does; with several, the others join when they answer.
  sims_ = std::make_unique<SimulatorLinks>(nh_, simulator_namespaces(nh_, settings_, naming));
  env_ = sims_->info(sims_->wait_for_first());

  training::DriverSource source;
  for (const auto& sim : *sims_) source.simulators.push_back(sim->ns());
  source.first = to_info(env_);
  source.config = read_config_parameters(pnh_);
  source.self = ros::this_node::getName();  // in a nodelet manager, the manager's
  source.log_name = "ppos_trainer";
  source.update_threads = settings_.num_threads > 0
                              ? settings_.num_threads
                              : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  driver_ = make_driver(settings_, source, naming, ros_log);
  checkpoint_dir_ = !settings_.checkpoint_dir.empty()
                        ? settings_.checkpoint_dir
                        : std::filesystem::absolute(driver_->run().settings().checkpoint_path)
                              .parent_path()
                              .string();

  episode_pub_ = pnh_.advertise<Episode>("episodes", 100);
  update_pub_ = pnh_.advertise<UpdateStats>("updates", 100);
  run_info_pub_ = pnh_.advertise<RunInfo>("run_info", 1, /*latch=*/true);
  evaluation_pub_ = pnh_.advertise<Evaluation>("evaluations", 100);
  run_info_pub_.publish(run_info_message(driver_->run(), ros::Time::now()));
  if (!settings_.bag.empty()) {
    run_bag_ = std::make_unique<RunBagWriter>(settings_.bag);  // throws naming it
    run_bag_->write_run_info(driver_->run(), ros::Time::now());
    ROS_INFO("ppos_trainer: recording the run to %s", settings_.bag.c_str());
  }
  const evaluation::PolicyEvaluator* evaluator = driver_->run().evaluator();
  if (evaluator && !settings_.episode_bag.empty()) {
    // Frames under the trainer's namespace (`a/eval/<body>` in /a): the episodes of trainings
    // in two namespaces replay side by side; in the root namespace `eval/<body>`, as always.
    episode_bag_ = std::make_unique<EpisodeBagWriter>(
        settings_.episode_bag, evaluator->pool().task(0).model(),
        normalised_tf_prefix(nh_.getNamespace()) + kEpisodeBodyPrefix);
    ROS_INFO("ppos_trainer: recording test episodes to %s", settings_.episode_bag.c_str());
  }
  get_action_srv_ = service_nh_.advertiseService("get_action", &TrainerNode::on_get_action, this);
  save_srv_ =
      service_nh_.advertiseService("save_checkpoint", &TrainerNode::on_save_checkpoint, this);
  info_srv_ = service_nh_.advertiseService("env_info", &TrainerNode::on_env_info, this);
  service_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &service_queue_);
  service_spinner_->start();

  bool over = false;
  {
    // The evaluation that a stopped run left undone belongs to its epoch: it comes first.
    std::lock_guard<std::mutex> lock(mutex_);
    const training::StepReport& report = driver_->start();
    over = report.run_over;
    record(report, ros::Time::now());
  }
  sims_->start_joining(
      [this](SimulatorLink& sim, const EnvInfo::Response& info) { return connect(sim, info); });
  watchdog_ = nh_.createSteadyTimer(ros::WallDuration(1.0), &TrainerNode::on_watchdog, this);
  start_diagnostics();
  ROS_INFO("%s", driver_->run().describe().c_str());
  if (over) end_of_run();
}

TrainerNode::~TrainerNode() {
  diagnostic_timer_.stop();
  end_timer_.stop();
  watchdog_.stop();  // its callback takes the lock and reads the driver
  // The links outlive the deferred calls that point at them: intake stops, the observation in
  // hand (if any) finishes under the lock, the queued calls go, and only then do the links end.
  // (Links cleared first let a queued call run on a freed link: another trainer of the same
  // process then read a stale simulator index and shut the process down.)
  closing_.store(true);
  if (sims_) {
    for (const auto& sim : *sims_) sim->shutdown();
  }
  { std::lock_guard<std::mutex> handled(mutex_); }
  nh_.getCallbackQueue()->removeByID(reinterpret_cast<std::uint64_t>(this));  // DeferredCalls
  if (sims_) sims_->clear();                                                  // their threads end
  if (service_spinner_) service_spinner_->stop();
  // Shutdown checkpoint (a finished run has written its final one already); the lock waits for
  // a save_checkpoint call in progress.
  std::lock_guard<std::mutex> lock(mutex_);
  if (driver_ && !driver_->finished()) {
    // An evaluation running beside the training goes into the bags before they close.
    record_in_bags(driver_->settle(), ros::Time::now());
    std::string message;
    if (driver_->run().save(driver_->run().settings().checkpoint_path, &message))
      ROS_INFO("ppos_trainer: shutting down: %s", message.c_str());
  }
  if (run_bag_) run_bag_->close();
  if (episode_bag_) episode_bag_->close();
}

bool TrainerNode::finished() const {
  return driver_ && driver_->finished();
}

bool TrainerNode::connect(SimulatorLink& sim, const EnvInfo::Response& info) {
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    driver_->join(sim.index(), to_info(info));  // throws for another task
    update_long_step_flags();
  } catch (const std::exception& e) {
    ROS_ERROR_THROTTLE(30.0, "%s", e.what());  // on /diagnostics too, as long as it is refused
    return false;
  }
  // A simulator of this process (a nodelet of this manager: nodelets publish under the
  // manager's name, as this trainer does) steps in the thread that publishes its actions, so
  // its link gets a lockstep thread of its own (SimulatorLink::connect()).
  const bool same_process =
      lockstep_thread_ == LockstepThread::kDelivering && info.node == ros::this_node::getName();
  sim.connect(
      info,
      [this](SimulatorLink& s, const ros::MessageEvent<const EnvObservation>& event,
             std::int64_t received_ns) { on_message(s, event, received_ns); },
      same_process);
  if (sim.own_thread()) {
    if (lockstep_cpu_ >= 0) sim.pin_own_thread(lockstep_cpu_);
  } else {
    apply_lockstep_cpu(
        pnh_, lockstep_cpu_,
        lockstep_thread_ == LockstepThread::kDelivering ? sim.delivering_queue() : nullptr);
  }
  if (sims_->size() > 1) {
    ROS_INFO("ppos_trainer: simulator %s (%s, %u envs) joins; observations on %s", sim.ns().c_str(),
             info.node.c_str(), info.num_envs, sim.observations_topic().c_str());
  }
  return true;
}

void TrainerNode::on_message(SimulatorLink& sim,
                             const ros::MessageEvent<const EnvObservation>& event,
                             std::int64_t received_ns) {
  // On the link's own thread every step runs there, the long ones too: that thread reads
  // nothing else, and the services have their own.
  if (sim.own_thread()) {
    handle(sim, event, received_ns, /*here=*/false);
    return;
  }
  // A long step running, this simulator's next one long, or older messages of it still queued:
  // the spinner takes it (in order), and this thread goes on reading.
  if (lockstep_thread_ == LockstepThread::kSpinner ||
      long_step_running_.load(std::memory_order_acquire) ||
      sim.long_step_next.load(std::memory_order_acquire) || sim.deferred.load() > 0) {
    defer(sim, event, received_ns);
    return;
  }
  handle(sim, event, received_ns, /*here=*/true);
}

void TrainerNode::defer(SimulatorLink& sim, const ros::MessageEvent<const EnvObservation>& event,
                        std::int64_t received_ns) {
  if (closing_.load()) return;
  ++sim.deferred;
  SimulatorLink* target = &sim;
  nh_.getCallbackQueue()->addCallback(
      boost::make_shared<DeferredCall>([this, target, event, received_ns] {
        handle(*target, event, received_ns, /*here=*/false);
        --target->deferred;
      }),
      reinterpret_cast<std::uint64_t>(this));  // removed by the destructor if still queued
}

void TrainerNode::handle(SimulatorLink& sim, const ros::MessageEvent<const EnvObservation>& event,
                         std::int64_t received_ns, bool here) {
  // Over TCPROS `here` is roscpp's network thread, where an exception would end the process on
  // the spot: the run is saved and the node ends through its shutdown path instead.
  try {
    std::unique_lock<std::mutex> lock(mutex_);
    if (closing_.load()) return;
    // A step the delivering thread took as short may have become long since (another
    // simulator's step brought the rollout's end nearer): the spinner takes it.
    const bool long_step = driver_->next_step_is_long(sim.index());
    if (here && long_step) {
      driver_->count_deferred(sim.index());
      lock.unlock();
      defer(sim, event, received_ns);
      return;
    }
    long_step_running_.store(long_step, std::memory_order_release);
    const EnvObservation& msg = *event.getConstMessage();
    training::ObservationView view = to_view(msg, event.getPublisherName(), received_ns);
    view.delivering_thread = here;
    const training::StepReport& report = driver_->step(sim.index(), view);
    update_long_step_flags();
    const EnvAction::ConstPtr answer = record(report, msg.header.stamp);
    const bool reset = report.request_reset, over = report.run_over;
    long_step_running_.store(false, std::memory_order_release);
    lock.unlock();
    if (answer) sim.publish(answer);
    if (reset) sim.request_reset();  // on its thread: a reset it never answers stalls nothing
    if (over) end_of_run();
  } catch (const std::exception& e) {
    long_step_running_.store(false, std::memory_order_release);
    ROS_FATAL("ppos_trainer: %s while answering %s; saving the run and shutting down", e.what(),
              sim.ns().c_str());
    abort_run(e.what());
  }
}

EnvAction::ConstPtr TrainerNode::record(const training::StepReport& report,
                                        const ros::Time& stamp) {
  const ros::Time now = ros::Time::now();
  const RunMessages messages = run_messages(*driver_, report, now);
  for (const Episode& e : messages.episodes) episode_pub_.publish(e);
  if (messages.update) update_pub_.publish(*messages.update);
  for (const Evaluation& e : messages.evaluations) evaluation_pub_.publish(e);
  record_in_bags(report, now);
  if (report.run_over) {
    // Complete and indexed: every message of the run is in them.
    if (run_bag_) run_bag_->close();
    if (episode_bag_) episode_bag_->close();
  }
  if (!report.send) return nullptr;
  return boost::make_shared<const EnvAction>(to_message(report.actions, stamp));
}

void TrainerNode::record_in_bags(const training::StepReport& report, const ros::Time& now) {
  if (run_bag_) run_bag_->write(*driver_, report, now);
  for (const training::EvaluationReport& e : report.evaluations) {
    if (e.recording && episode_bag_) episode_bag_->write(*e.recording);
  }
}

void TrainerNode::end_of_run() {
  const long budget = driver_->run().agent().config().total_steps;
  if (!settings_.shutdown_when_done) {
    ROS_INFO(
        "ppos_trainer: the budget of %ld steps is spent; the node stays up "
        "(shutdown_when_done false)",
        budget);
    return;
  }
  ROS_INFO(
      "ppos_trainer: the budget of %ld steps is spent: the simulators are told that the run "
      "is over, and the trainer ends when they have",
      budget);
  end_deadline_ = ros::SteadyTime::now() + ros::WallDuration(kSimulatorsEndSeconds);
  end_timer_ = nh_.createSteadyTimer(ros::WallDuration(0.1), [this](const ros::SteadyTimerEvent&) {
    const bool gone =
        std::all_of(sims_->begin(), sims_->end(), [](const auto& sim) { return sim->gone(); });
    if (gone || ros::SteadyTime::now() > end_deadline_) {
      end_timer_.stop();
      end_launch_or_node();
    }
  });
}

void TrainerNode::update_long_step_flags() {
  for (const auto& sim : *sims_) {
    sim->long_step_next.store(driver_->next_step_is_long(sim->index()), std::memory_order_release);
  }
}

void TrainerNode::abort_run(const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    driver_->set_error("stopped: " + why);
    record_in_bags(driver_->settle(), ros::Time::now());
    std::string message;
    if (driver_->run().save(driver_->run().settings().checkpoint_path, &message))
      ROS_INFO("ppos_trainer: %s", message.c_str());
    if (run_bag_) run_bag_->close();
    if (episode_bag_) episode_bag_->close();
  }
  ros::requestShutdown();  // a failure: the launch ends on it (the trainer is required)
}

void TrainerNode::on_watchdog(const ros::SteadyTimerEvent&) {
  std::lock_guard<std::mutex> lock(mutex_);
  driver_->check_timeouts(training::steady_ns());
}

bool TrainerNode::on_save_checkpoint(SaveCheckpoint::Request& req, SaveCheckpoint::Response& res) {
  res.path = req.path.empty() ? driver_->run().settings().checkpoint_path : req.path;
  // Any node may call the service: it writes only into the checkpoint directory, not wherever a
  // caller asks (over a user's files).
  const std::string refusal = training::outside_directory(res.path, checkpoint_dir_);
  if (!refusal.empty()) {
    res.success = false;
    res.message = "refused: " + refusal + " (parameter " + pnh_.resolveName("checkpoint_dir") +
                  " sets the directory)";
    ROS_ERROR("ppos_trainer: save_checkpoint to '%s' %s", res.path.c_str(), res.message.c_str());
    return true;
  }
  // This runs on the service thread: wait until the learner is between steps.
  std::lock_guard<std::mutex> lock(mutex_);
  res.success = driver_->run().save(res.path, &res.message);
  return true;
}

bool TrainerNode::on_get_action(GetAction::Request& req, GetAction::Response& res) {
  const auto snapshot = driver_->run().trainer().policy_snapshot();  // safe from any thread
  if (snapshot != served_source_) {
    served_ = *snapshot;
    served_source_ = snapshot;
  }
  return answer_get_action(served_, req, res, "ppos_trainer");
}

bool TrainerNode::on_env_info(EnvInfo::Request&, EnvInfo::Response& res) {
  // Not under mutex_ (this thread answers during updates): env_ is set before the services
  // start, and the refusal counts are atomic.
  res = env_;
  res.mode = "trainer";
  res.node = ros::this_node::getName();
  res.peer = env_.node;
  res.refused_foreign = driver_->refused_foreign();
  res.refused_stale = 0;  // the simulator's counts when the trainer started: not the trainer's
  res.refused_invalid = 0;
  res.success = true;
  return true;
}

void TrainerNode::start_diagnostics() {
  // Statuses every ~diagnostic_period seconds of wall clock, forced from a steady timer: the
  // updater's own schedule reads ros::Time, which is the simulator's /clock under
  // /use_sim_time. One status per simulator (named after its namespace), one for the run.
  updater_.setHardwareID(core::to_string(driver_->run().agent().config().method) + " on " +
                         env_.task);
  for (const auto& sim : *sims_) {
    const int index = sim->index();
    updater_.add("simulator " + sim->ns(),
                 [this, index](diagnostic_updater::DiagnosticStatusWrapper& status) {
                   std::lock_guard<std::mutex> lock(mutex_);
                   fill_status(driver_->simulator_health(index, training::steady_ns()), status);
                 });
  }
  updater_.add("training", [this](diagnostic_updater::DiagnosticStatusWrapper& status) {
    std::lock_guard<std::mutex> lock(mutex_);
    fill_status(driver_->health(training::steady_ns()), status);
  });
  diagnostic_timer_ =
      nh_.createSteadyTimer(ros::WallDuration(updater_.getPeriod()),
                            [this](const ros::SteadyTimerEvent&) { updater_.force_update(); });
}

}  // namespace ppos::nodes
