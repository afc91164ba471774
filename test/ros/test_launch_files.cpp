// train.launch, sim.launch, evaluate.launch, serve.launch and bench_collection.launch run as a
// user runs them: `roslaunch` in a subprocess, on the test's roscore, within a time limit. A
// launch that cannot work must end (never wait forever) and say why; a finished one ends as a
// success (exit status 0, no banner); a launch must not read what an earlier one left on the
// parameter server.
// machines.launch (an example needing a second host) is parsed only.

#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

namespace fs = std::filesystem;

namespace {

struct LaunchResult {
  int status = -1;         ///< roslaunch's exit status
  bool timed_out = false;  ///< the time limit ended it
  std::string output;      ///< stdout and stderr
};

/// Runs the shell command `command` to its end: its output (stdout; add 2>&1 for stderr) into
/// `output`, and its wait status as pclose() gives it (-1: it could not be started).
int run_command(const std::string& command, std::string& output) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0;)
    output.append(buffer, n);
  return ::pclose(pipe);
}

/// Runs `roslaunch ARGS` and waits for it to end, at most `limit` seconds (then SIGINT, as
/// Ctrl-C, and SIGKILL 20 s later).
LaunchResult roslaunch(const std::string& args, int limit = 150) {
  const std::string command =
      "timeout -s INT -k 20 " + std::to_string(limit) + " roslaunch --no-summary " + args + " 2>&1";
  LaunchResult r;
  const int status = run_command(command, r.output);
  if (status == -1) return r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.timed_out = r.status == 124 || r.status == 128 + 9;
  return r;
}

/// A `roslaunch ARGS` running in the background (output to a file) until stop().
class BackgroundLaunch {
 public:
  BackgroundLaunch(const std::string& args, const std::string& log) : log_(log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      const std::string command = "exec roslaunch --no-summary " + args + " >" + log + " 2>&1";
      ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  BackgroundLaunch(const BackgroundLaunch&) = delete;
  BackgroundLaunch& operator=(const BackgroundLaunch&) = delete;
  ~BackgroundLaunch() { stop(); }
  /// Ends it as Ctrl-C does (SIGKILL after 20 s) and returns its output.
  std::string stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGINT);
      int status = 0;
      for (int i = 0; i < 200 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (::waitpid(pid_, &status, WNOHANG) == 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
      }
      pid_ = -1;
    }
    std::ifstream in(log_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
};

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("ppos_launch_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

/// What `roslaunch ARGS` would start, read by roslaunch's own loader without starting it: per
/// node (full name) its remappings "from=to" in order, and every parameter (full name) with
/// its value as Python's repr. `file` is a launch file of the package, `args` NAME:=VALUE ones.
struct LaunchConfig {
  std::map<std::string, std::vector<std::string>> remaps;
  std::map<std::string, std::string> params;
  std::map<std::string, std::string> machines;  ///< per node, the address of its machine
  int status = -1;
  std::string output;
};

/// roslaunch's own loader in one Python process for the whole test program, fed a launch file
/// and its arguments per line: a configuration costs about 0.2 s there, against 0.8 s in a
/// process of its own (Python's and roslaunch's imports), and this suite reads about 80.
class LaunchConfigReader {
 public:
  static LaunchConfigReader& instance() {
    static LaunchConfigReader reader;
    return reader;
  }
  /// The loader's lines for `file` (a launch file of the package) with `args` (NAME:=VALUE
  /// words), and 0, or a traceback and 1 when it refuses them; -1 when the reader has died.
  std::pair<int, std::string> read(const std::string& file, const std::string& args) {
    if (to_ == nullptr || from_ == nullptr) return {-1, "the launch config reader did not start"};
    std::fprintf(to_, "%s %s\n", file.c_str(), args.c_str());
    std::fflush(to_);
    std::string output;
    char buffer[4096];
    while (std::fgets(buffer, sizeof(buffer), from_) != nullptr) {
      if (buffer[0] == '\x1e') return {std::atoi(buffer + 1), output};  // the end of one answer
      output += buffer;
    }
    return {-1, output + "(the launch config reader ended)"};
  }

 private:
  static constexpr const char* kScript =
      "import shlex, sys, traceback, rospkg, roslaunch.config\n"
      "launch_dir = rospkg.RosPack().get_path('ppos') + '/launch/'\n"
      "for request in sys.stdin:\n"
      "    words = shlex.split(request)\n"
      "    lines, status = [], 0\n"
      "    try:\n"
      "        sys.argv = ['launch'] + words[1:]\n"
      // Machines unassigned, as `roslaunch --nodes` leaves them: assigning resolves each
      // machine's address, and machines.launch's default hosts do not exist.
      "        config = roslaunch.config.load_config_default([launch_dir + words[0]], None,\n"
      "                                                      assign_machines=False)\n"
      "        for n in config.nodes:\n"
      "            name = n.namespace + n.name\n"
      "            lines.append(' '.join(['node', name] + [a + '=' + b for a, b in "
      "n.remap_args]))\n"
      "            machine = config.machines.get(n.machine_name) if n.machine_name else None\n"
      "            lines.append('machine %s %s' % (name, machine.address if machine else "
      "'localhost'))\n"
      "        for name, p in sorted(config.params.items()):\n"
      "            lines.append('param %s %r' % (name, p.value))\n"
      "    except BaseException:\n"  // SystemExit too: roslaunch exits on some errors
      "        lines, status = [traceback.format_exc()], 1\n"
      "    sys.stdout.write(''.join(l + '\\n' for l in lines) + '\\x1e%d\\n' % status)\n"
      "    sys.stdout.flush()\n";

  LaunchConfigReader() {
    int requests[2], answers[2];
    if (::pipe(requests) != 0 || ::pipe(answers) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(requests[0], STDIN_FILENO);
      ::dup2(answers[1], STDOUT_FILENO);
      for (int fd : {requests[0], requests[1], answers[0], answers[1]}) ::close(fd);
      ::execl("/usr/bin/python3", "python3", "-c", kScript, static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(requests[0]);
    ::close(answers[1]);
    to_ = ::fdopen(requests[1], "w");
    from_ = ::fdopen(answers[0], "r");
  }
  ~LaunchConfigReader() {
    if (to_ != nullptr) std::fclose(to_);  // end of input: the reader ends
    if (from_ != nullptr) std::fclose(from_);
    if (pid_ > 0) ::waitpid(pid_, nullptr, 0);
  }

  pid_t pid_ = -1;
  FILE* to_ = nullptr;
  FILE* from_ = nullptr;
};

LaunchConfig launch_config(const std::string& file, const std::string& args) {
  LaunchConfig c;
  std::tie(c.status, c.output) = LaunchConfigReader::instance().read(file, args);
  std::istringstream lines(c.output);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string kind, name;
    words >> kind >> name;
    if (kind == "node") {
      auto& remaps = c.remaps[name];
      for (std::string r; words >> r;) remaps.push_back(r);
    } else if (kind == "machine") {
      words >> c.machines[name];
    } else if (kind == "param") {
      std::string value;
      std::getline(words, value);
      c.params[name] = value.empty() ? value : value.substr(1);
    }
  }
  EXPECT_EQ(c.status, 0) << file << " " << args << ":\n" << c.output;
  return c;
}

/// The node names `roslaunch ppos FILE ARGS` would start (`command`: "ppos FILE ARGS").
std::set<std::string> launch_nodes(const std::string& command) {
  std::istringstream words(command);
  std::string package, file, args, word;
  words >> package >> file;
  while (words >> word) args += (args.empty() ? "" : " ") + word;
  std::set<std::string> nodes;
  for (const auto& [name, remaps] : launch_config(file, args).remaps) nodes.insert(name);
  return nodes;
}

/// The parameters of `params` under `prefix` (a node's full name and '/'), named relative to it.
std::map<std::string, std::string> params_under(const std::map<std::string, std::string>& params,
                                                const std::string& prefix) {
  std::map<std::string, std::string> under;
  for (const auto& [name, value] : params) {
    if (name.rfind(prefix, 0) == 0) under[name.substr(prefix.size())] = value;
  }
  return under;
}

/// InvertedPendulum on 4 environments without evaluations; with kShortRun, 2,048 steps.
const std::string kTask =
    "ppos train.launch task:=InvertedPendulum epochs:=0 num_envs:=4 tf_rate:=0 ";
const std::string kShortRun = kTask + "total_steps:=2048 ";

}  // namespace

// Names of nodes never collide between the package's launch files, so that none of them
// replaces a node of another that runs (an evaluation next to a training, a benchmark...).
// Launches of one family run instead of each other (a training is train.launch, or
// train.launch local_sim:=false with sim.launch, or machines.launch), never side by side.
TEST(LaunchFiles, NodeNamesNeverCollide) {
  struct Launch {
    std::string family, args;
  };
  const std::map<std::string, Launch> launches = {
      {"train", {"train", "ppos train.launch"}},
      {"train (nodelet)", {"train", "ppos train.launch nodelet:=true"}},
      {"train (ns:=a)", {"train a", "ppos train.launch ns:=a"}},
      {"train (ns:=b, nodelet)", {"train b", "ppos train.launch ns:=b nodelet:=true"}},
      {"train (local_sim:=false)", {"train", "ppos train.launch local_sim:=false"}},
      {"sim", {"train", "ppos sim.launch"}},
      {"machines", {"train", "ppos machines.launch"}},
      {"evaluate", {"evaluate", "ppos evaluate.launch checkpoint:=/tmp/x.ckpt"}},
      {"serve", {"serve", "ppos serve.launch checkpoint:=/tmp/x.ckpt"}},
      {"control", {"serve", "ppos control.launch checkpoint:=/tmp/x.ckpt"}},
      {"sim (mode:=robot)", {"train", "ppos sim.launch mode:=robot"}},
      {"watch", {"watch", "ppos watch.launch checkpoint:=/tmp/x.ckpt"}},
      {"train (num_sims:=3)", {"train", "ppos train.launch num_sims:=3"}},
      {"train (num_sims:=2, nodelet)", {"train", "ppos train.launch num_sims:=2 nodelet:=true"}},
      {"sim (index:=1)", {"train", "ppos sim.launch index:=1"}},
      {"machines (two hosts)", {"train", "ppos machines.launch sim_host_2:=b"}},
      {"bench_collection", {"bench_collection", "ppos bench_collection.launch"}},
      {"bench_collection (num_sims:=4)",
       {"bench_collection", "ppos bench_collection.launch num_sims:=4"}},
      {"bench_collection (nodelet)",
       {"bench_collection", "ppos bench_collection.launch nodelet:=true"}}};
  std::map<std::string, std::set<std::string>> nodes;
  for (const auto& [name, launch] : launches) {
    nodes[name] = launch_nodes(launch.args);
    ASSERT_FALSE(nodes[name].empty()) << name;
  }
  for (const auto& [a, nodes_a] : nodes) {
    for (const auto& [b, nodes_b] : nodes) {
      if (a >= b || launches.at(a).family == launches.at(b).family) continue;
      for (const std::string& node : nodes_a) {
        EXPECT_FALSE(nodes_b.count(node)) << node << " is started by " << a << " and " << b;
      }
    }
  }
}

// train.launch local_sim:=false leaves out its simulator and nothing else; sim.launch starts
// that simulator under the same name, and machines.launch starts both halves.
TEST(LaunchFiles, LocalSimFalseAndSimLaunchSplitTrainLaunch) {
  const std::string bag = " bag:=/tmp/x.bag";
  const std::set<std::string> whole = launch_nodes("ppos train.launch" + bag);
  const std::set<std::string> trainer = launch_nodes("ppos train.launch local_sim:=false" + bag);
  const std::set<std::string> sim = launch_nodes("ppos sim.launch");
  EXPECT_EQ(sim, std::set<std::string>{"/ppos_sim"});
  EXPECT_EQ(trainer, std::set<std::string>{"/ppos_trainer"});  // the trainer writes the bag
  std::set<std::string> both = trainer;
  both.insert(sim.begin(), sim.end());
  EXPECT_EQ(both, whole);
  EXPECT_EQ(launch_nodes("ppos machines.launch" + bag), whole);
  EXPECT_EQ(launch_nodes("ppos train.launch nodelet:=true local_sim:=false"),
            (std::set<std::string>{"/ppos_manager", "/ppos_trainer"}));
  EXPECT_EQ(launch_nodes("ppos sim.launch ns:=sim_b"), std::set<std::string>{"/sim_b"});
}

// machines.launch puts the simulator, and only it, on the remote machine, through its
// env-loader, advertising the remote host's address (not this host's ROS_IP).
TEST(LaunchFiles, MachinesLaunchPutsTheSimulatorOnTheRemoteHost) {
  const std::string script =
      "import sys; sys.argv = ['machines', 'sim_host:=10.0.0.12', 'sim_user:=someone', "
      "'sim_env_loader:=/srv/ppos_env.sh', 'task:=InvertedPendulum']\n"
      "import rospkg, roslaunch.config\n"
      "path = rospkg.RosPack().get_path('ppos') + '/launch/machines.launch'\n"
      "config = roslaunch.config.load_config_default([path], None)\n"
      "for n in config.nodes:\n"
      "    m = n.machine\n"
      "    print(n.namespace + n.name, m.address, m.user, m.env_loader, dict(n.env_args)"
      "['ROS_HOSTNAME'], config.params[n.namespace + n.name + '/task'].value "
      "if n.type == 'ppos_sim' else '-')\n";
  const std::string file = temp_path("machines.py");
  std::ofstream(file) << script;
  std::string output;
  const int status =
      run_command("env -u ROS_HOSTNAME ROS_IP=10.0.0.1 /usr/bin/python3 " + file + " 2>&1", output);
  ASSERT_NE(status, -1);
  EXPECT_EQ(status, 0) << output;
  fs::remove(file);
  EXPECT_TRUE(contains(output,
                       "/ppos_sim 10.0.0.12 someone /srv/ppos_env.sh 10.0.0.12 "
                       "InvertedPendulum\n"))
      << output;
  EXPECT_TRUE(contains(output, "/ppos_trainer localhost None None 10.0.0.1 -\n")) << output;
}

// Arguments the simulator refuses end the launch at once with a failing status and the reason.
TEST(TrainLaunch, ArgumentsTheSimulatorRefusesFailTheLaunch) {
  const std::map<std::string, std::string> cases = {
      {"num_envs:=0", "num_envs:=0 must be a positive integer"},
      {"num_threads:=0", "num_threads:=0 must be a positive integer"},
      {"num_envs:=-2", "num_envs:=-2 must be a positive integer"},
      {"task:=NoSuchTask", "NoSuchTask.yaml"}};
  for (const auto& [args, reason] : cases) {
    const LaunchResult r = roslaunch("ppos train.launch " + args, 90);
    EXPECT_FALSE(r.timed_out) << args << " did not end:\n" << r.output;
    EXPECT_NE(r.status, 0) << args << ":\n" << r.output;
    EXPECT_TRUE(contains(r.output, reason)) << args << ":\n" << r.output;
  }
}

// sim.launch refuses what train.launch refuses for its simulator, before anything starts.
TEST(SimLaunch, ArgumentsTheSimulatorRefusesFailTheLaunch) {
  const std::map<std::string, std::string> cases = {
      {"num_envs:=0", "sim.launch: num_envs:=0 must be a positive integer"},
      {"num_threads:=x", "sim.launch: num_threads:=x must be a positive integer"},
      {"mode:=realtime", "sim.launch: mode:=realtime must be lockstep or robot"}};
  for (const auto& [args, reason] : cases) {
    const LaunchResult r = roslaunch("ppos sim.launch " + args, 90);
    EXPECT_FALSE(r.timed_out) << args << " did not end:\n" << r.output;
    EXPECT_NE(r.status, 0) << args << ":\n" << r.output;
    EXPECT_TRUE(contains(r.output, reason)) << args << ":\n" << r.output;
  }
}

// control.launch wires the controller to the robot's topics by remapping alone, and passes only
// the settings given; sim.launch mode:=robot is one environment with the same topics.
TEST(ControlLaunch, TheRobotsTopicsAreRemapsAndTheDefaultsTheNodes) {
  const LaunchConfig c = launch_config(
      "control.launch",
      "checkpoint:=/tmp/x.ckpt joint_states:=/arm/joint_states command:=/arm/effort/command "
      "task:=CartPoleSwingUp");
  EXPECT_EQ(c.remaps.at("/ppos_policy"),
            (std::vector<std::string>{"joint_states=/arm/joint_states", "odom=odom",
                                      "command=/arm/effort/command"}))
      << c.output;
  const auto p = params_under(c.params, "/ppos_policy/");
  EXPECT_EQ(p.at("controller"), "True");
  EXPECT_EQ(p.at("enabled"), "False");
  EXPECT_EQ(p.at("safe_command"), "'zero'");
  EXPECT_EQ(p.at("task"), "'CartPoleSwingUp'");
  EXPECT_EQ(p.count("rate"), 0u);  // the node's default: the task's control rate
  EXPECT_EQ(p.count("state_timeout"), 0u);
  EXPECT_EQ(params_under(launch_config("control.launch", "checkpoint:=/tmp/x.ckpt").params,
                         "/ppos_policy/")
                .count("task"),
            0u);  // the checkpoint's

  const LaunchConfig sim = launch_config("sim.launch", "mode:=robot num_envs:=8");
  EXPECT_EQ(sim.remaps.at("/ppos_sim"),
            (std::vector<std::string>{"joint_states=joint_states", "odom=odom", "command=command"}))
      << sim.output;
  EXPECT_EQ(sim.params.at("/ppos_sim/mode"), "'robot'");
  EXPECT_EQ(sim.params.at("/ppos_sim/num_envs"), "1");
}

// The trainer of train.launch local_sim:=false trains with the simulator of a separate
// sim.launch on the same master, to the end of its budget (the split, on one host).
TEST(SimLaunch, TrainsWithATrainerLaunchedWithoutItsSimulator) {
  BackgroundLaunch sim("ppos sim.launch task:=InvertedPendulum num_envs:=4 tf_rate:=0 seed:=3",
                       temp_path("sim_launch.log"));
  const LaunchResult r =
      roslaunch(kShortRun + "local_sim:=false seed:=3 checkpoint:=" + temp_path("split.ckpt"));
  const std::string sim_output = sim.stop();
  fs::remove(temp_path("sim_launch.log"));
  fs::remove(temp_path("split.ckpt"));
  EXPECT_FALSE(r.timed_out) << r.output << "\nsim.launch:\n" << sim_output;
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "the budget of 2048 steps is spent"))
      << r.output << "\nsim.launch:\n"
      << sim_output;
  EXPECT_FALSE(contains(r.output, "process[ppos_sim")) << r.output;
  EXPECT_TRUE(contains(sim_output, "process[ppos_sim")) << sim_output;
}

// A simulator that fails at start (here: pinned to a CPU that does not exist) ends the launch
// with its reason instead of leaving the trainer waiting for it. (roslaunch itself exits 0 when
// a required node dies.)
TEST(TrainLaunch, ASimulatorThatFailsAtStartEndsTheLaunch) {
  const int cpus = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string n = std::to_string(cpus + 1);
  const LaunchResult r =
      roslaunch(kShortRun + "cpu_affinity:=true num_threads:=" + n + " num_envs:=" + n +
                " checkpoint:=" + temp_path("failing_sim.ckpt"));
  EXPECT_FALSE(r.timed_out) << "the launch did not end:\n" << r.output;
  EXPECT_TRUE(contains(r.output, "/ppos_sim/worker_cpus")) << r.output;
  EXPECT_TRUE(contains(r.output, "REQUIRED process [ppos_sim")) << r.output;
}

namespace {

std::set<std::string> node_names(const LaunchConfig& c) {
  std::set<std::string> names;
  for (const auto& [name, remaps] : c.remaps) names.insert(name);
  return names;
}

}  // namespace

// num_sims:=1, the default, is the one simulator of before: ppos_sim on /observations and
// /actions (no remapping), and a trainer without `sims`.
TEST(TrainLaunch, OneSimulatorIsTheDefaultSetup) {
  for (const std::string mode : {"", " nodelet:=true"}) {
    const LaunchConfig plain = launch_config("train.launch", "seed:=7" + mode);
    LaunchConfig one = launch_config("train.launch", "seed:=7 num_sims:=1" + mode);
    EXPECT_EQ(one.params, plain.params) << mode;
    EXPECT_EQ(one.remaps, plain.remaps) << mode;
    std::set<std::string> expected = {"/ppos_sim", "/ppos_trainer"};
    if (!mode.empty()) expected.insert("/ppos_manager");
    EXPECT_EQ(node_names(one), expected) << one.output;
    EXPECT_TRUE(one.remaps["/ppos_sim"].empty()) << one.output;
    EXPECT_EQ(one.params["/ppos_sim/seed"], "7");
    EXPECT_FALSE(one.params.count("/ppos_trainer/sims")) << one.output;
  }
}

// num_sims:=K > 1: simulators ppos_sim_0..ppos_sim_K-1, each as ppos_sim would be but for its
// seed (seed + k) and its topics (ppos_sim_k/observations, ppos_sim_k/actions), and the
// trainer's parameters of K = 1 plus the list of them (`sims`).
TEST(TrainLaunch, SeveralSimulatorsHaveTheirOwnNamesSeedsAndTopics) {
  for (const std::string mode : {"", " nodelet:=true"}) {
    const LaunchConfig one = launch_config("train.launch", "seed:=7" + mode);
    const std::map<std::string, std::string> sim = params_under(one.params, "/ppos_sim/");
    const std::map<std::string, std::string> trainer = params_under(one.params, "/ppos_trainer/");
    ASSERT_FALSE(sim.empty()) << one.output;
    for (const int k : {2, 4}) {
      const std::string args = "seed:=7 num_sims:=" + std::to_string(k) + mode;
      LaunchConfig c = launch_config("train.launch", args);
      std::set<std::string> expected = {"/ppos_trainer"};
      if (!mode.empty()) expected.insert("/ppos_manager");
      std::string list;
      for (int i = 0; i < k; ++i) {
        const std::string name = "ppos_sim_" + std::to_string(i);
        expected.insert("/" + name);
        list += (i == 0 ? "" : ", ") + ("'" + name + "'");
        EXPECT_EQ(c.remaps["/" + name],
                  (std::vector<std::string>{"observations=" + name + "/observations",
                                            "actions=" + name + "/actions"}))
            << args;
        std::map<std::string, std::string> p = params_under(c.params, "/" + name + "/");
        EXPECT_EQ(p["seed"], std::to_string(7 + i)) << args << " " << name;
        // The two threads of num_threads' default are shared out: one each.
        EXPECT_EQ(p["num_threads"], "1") << args << " " << name;
        p["seed"] = "7";
        p["num_threads"] = "2";
        EXPECT_EQ(p, sim) << args << " " << name;
      }
      EXPECT_EQ(node_names(c), expected) << args << ":\n" << c.output;
      std::map<std::string, std::string> t = params_under(c.params, "/ppos_trainer/");
      EXPECT_EQ(t["sims"], "[" + list + "]") << args;
      t.erase("sims");
      EXPECT_EQ(t, trainer) << args;
    }
  }
}

// A num_sims that is not a positive integer ends the launch at once, with the reason.
TEST(TrainLaunch, ANumSimsThatIsNotAPositiveIntegerFailsTheLaunch) {
  for (const std::string bad : {"0", "-1", "x", "1.5"}) {
    const LaunchResult r = roslaunch("ppos train.launch num_sims:=" + bad, 60);
    EXPECT_FALSE(r.timed_out) << bad << " did not end:\n" << r.output;
    EXPECT_EQ(r.status, 1) << bad << ":\n" << r.output;
    EXPECT_TRUE(
        contains(r.output, "train.launch: num_sims:=" + bad + " must be a positive integer"))
        << r.output;
    EXPECT_FALSE(contains(r.output, "process[")) << r.output;
  }
  const LaunchResult r = roslaunch("ppos bench_collection.launch num_sims:=0", 60);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "bench_collection.launch: num_sims:=0 must be a positive integer"))
      << r.output;
}

// train.launch num_sims:=2 local_sim:=false leaves out both simulators and nothing else;
// sim.launch index:=0 and index:=1 (on any host) start them as train.launch would, and
// machines.launch with a second host starts all of it.
TEST(LaunchFiles, SeveralSimulatorsSplitLikeOne) {
  // Split, each simulator has its host's num_threads (2); together on one host they share
  // num_threads: 4 gives the same 2 each.
  const LaunchConfig whole = launch_config("train.launch", "num_sims:=2 seed:=7 num_threads:=4");
  LaunchConfig split = launch_config("train.launch", "num_sims:=2 seed:=7 local_sim:=false");
  EXPECT_EQ(node_names(split), std::set<std::string>{"/ppos_trainer"}) << split.output;
  for (const std::string index : {"0", "1"}) {
    const LaunchConfig sim = launch_config("sim.launch", "seed:=7 index:=" + index);
    EXPECT_EQ(node_names(sim), std::set<std::string>{"/ppos_sim_" + index}) << sim.output;
    split.remaps.insert(sim.remaps.begin(), sim.remaps.end());
    split.params.insert(sim.params.begin(), sim.params.end());
  }
  EXPECT_EQ(split.remaps, whole.remaps);
  EXPECT_EQ(split.params, whole.params);

  const LaunchConfig machines =
      launch_config("machines.launch", "sim_host:=10.0.0.12 sim_host_2:=10.0.0.13 seed:=7");
  EXPECT_EQ(machines.remaps, whole.remaps) << machines.output;
  EXPECT_EQ(machines.params, whole.params) << machines.output;
  EXPECT_EQ(machines.machines, (std::map<std::string, std::string>{{"/ppos_trainer", "localhost"},
                                                                   {"/ppos_sim_0", "10.0.0.12"},
                                                                   {"/ppos_sim_1", "10.0.0.13"}}))
      << machines.output;
  // Without the second host, machines.launch and sim.launch are those of one simulator.
  const LaunchConfig single = launch_config("machines.launch", "sim_host:=10.0.0.12 seed:=7");
  EXPECT_EQ(single.params, launch_config("train.launch", "seed:=7").params);
  EXPECT_EQ(launch_config("sim.launch", "seed:=7").remaps,
            (std::map<std::string, std::vector<std::string>>{{"/ppos_sim", {}}}));
}

// cpu_affinity:=true with num_sims:=K: simulator k's lockstep thread and workers on CPUs of
// their own (from k x num_threads / K on), the trainer unpinned; with one simulator, both
// lockstep threads on CPU 0 and the workers on 1..num_threads-1. Likewise with nodelets.
TEST(TrainLaunch, CpuAffinityGivesEachSimulatorItsOwnCpus) {
  LaunchConfig one = launch_config("train.launch", "cpu_affinity:=true num_threads:=3");
  EXPECT_EQ(one.params["/ppos_sim/lockstep_cpu"], "0") << one.output;
  EXPECT_EQ(one.params["/ppos_sim/worker_cpus"], "[1, 2]") << one.output;
  EXPECT_EQ(one.params["/ppos_trainer/lockstep_cpu"], "0") << one.output;

  LaunchConfig four =
      launch_config("train.launch", "cpu_affinity:=true num_sims:=2 num_threads:=4");
  EXPECT_EQ(four.params["/ppos_sim_0/num_threads"], "2") << four.output;
  EXPECT_EQ(four.params["/ppos_sim_0/lockstep_cpu"], "0") << four.output;
  EXPECT_EQ(four.params["/ppos_sim_0/worker_cpus"], "[1]") << four.output;
  EXPECT_EQ(four.params["/ppos_sim_1/num_threads"], "2") << four.output;
  EXPECT_EQ(four.params["/ppos_sim_1/lockstep_cpu"], "2") << four.output;
  EXPECT_EQ(four.params["/ppos_sim_1/worker_cpus"], "[3]") << four.output;
  EXPECT_FALSE(four.params.count("/ppos_trainer/lockstep_cpu")) << four.output;

  // More simulators than threads: one thread each, the CPUs taken in turn.
  LaunchConfig three = launch_config("train.launch", "cpu_affinity:=true num_sims:=3");
  for (const auto& [sim, cpu] : std::map<std::string, std::string>{
           {"/ppos_sim_0", "0"}, {"/ppos_sim_1", "1"}, {"/ppos_sim_2", "0"}}) {
    EXPECT_EQ(three.params[sim + "/num_threads"], "1") << sim << three.output;
    EXPECT_EQ(three.params[sim + "/lockstep_cpu"], cpu) << sim << three.output;
    EXPECT_EQ(three.params[sim + "/worker_cpus"], "[]") << sim << three.output;
  }

  // Nodelets: the simulator steps on the trainer's link thread, which the trainer pins; with
  // several simulators only their workers are pinned.
  LaunchConfig nodelet =
      launch_config("train.launch", "nodelet:=true cpu_affinity:=true num_threads:=3");
  EXPECT_EQ(nodelet.params["/ppos_trainer/lockstep_cpu"], "0") << nodelet.output;
  EXPECT_FALSE(nodelet.params.count("/ppos_sim/lockstep_cpu")) << nodelet.output;
  EXPECT_EQ(nodelet.params["/ppos_sim/worker_cpus"], "[1, 2]") << nodelet.output;
  LaunchConfig nodelets =
      launch_config("train.launch", "nodelet:=true cpu_affinity:=true num_sims:=2 num_threads:=4");
  EXPECT_FALSE(nodelets.params.count("/ppos_trainer/lockstep_cpu")) << nodelets.output;
  for (const auto& [sim, cpus] :
       std::map<std::string, std::string>{{"/ppos_sim_0", "[1]"}, {"/ppos_sim_1", "[3]"}}) {
    EXPECT_FALSE(nodelets.params.count(sim + "/lockstep_cpu")) << sim << nodelets.output;
    EXPECT_EQ(nodelets.params[sim + "/worker_cpus"], cpus) << sim << nodelets.output;
  }
}

// sim.launch refuses an index that is not an integer >= 0.
TEST(SimLaunch, ABadIndexFailsTheLaunch) {
  const LaunchResult r = roslaunch("ppos sim.launch index:=-1", 60);
  EXPECT_FALSE(r.timed_out) << r.output;
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "sim.launch: index:=-1 must be empty or an integer >= 0"))
      << r.output;
}

// Simulator 1 of several, running, publishes and subscribes on its own topics only (what the
// master says, not what the launch file says).
TEST(SimLaunch, SimulatorKRunsOnItsOwnTopics) {
  const std::string log = temp_path("sim_index.log");
  BackgroundLaunch sim("ppos sim.launch task:=InvertedPendulum num_envs:=2 tf_rate:=0 index:=1",
                       log);
  std::set<std::string> published, subscribed;
  for (int i = 0; i < 600 && !(published.count("/ppos_sim_1/observations") &&
                               subscribed.count("/ppos_sim_1/actions"));
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    XmlRpc::XmlRpcValue request, response, payload;
    request[0] = ros::this_node::getName();
    if (!ros::master::execute("getSystemState", request, response, payload, false)) continue;
    published.clear();
    subscribed.clear();
    for (int kind = 0; kind < 2; ++kind) {
      for (int t = 0; t < payload[kind].size(); ++t) {
        for (int n = 0; n < payload[kind][t][1].size(); ++n) {
          if (static_cast<std::string>(payload[kind][t][1][n]) == "/ppos_sim_1") {
            (kind == 0 ? published : subscribed).insert(payload[kind][t][0]);
          }
        }
      }
    }
  }
  const std::string output = sim.stop();
  fs::remove(log);
  EXPECT_TRUE(published.count("/ppos_sim_1/observations")) << output;
  EXPECT_TRUE(subscribed.count("/ppos_sim_1/actions")) << output;
  EXPECT_FALSE(published.count("/observations")) << output;
  EXPECT_FALSE(subscribed.count("/actions")) << output;
}

// train.launch ns:=NS puts the whole training, in every setup, under /NS: the same nodes,
// parameters and remappings (all relative) as in the root namespace, each under /NS, apart from
// the global /use_sim_time; the default (empty) ns changes nothing. A namespaced training's
// default checkpoint is its own.
TEST(TrainLaunch, NsPutsTheWholeTrainingInANamespace) {
  const std::set<std::string> global = {"/use_sim_time", "/rosdistro", "/rosversion"};
  for (const std::string setup : {"", "nodelet:=true", "num_sims:=2", "num_sims:=2 nodelet:=true",
                                  "local_sim:=false", "record_topics:=/x"}) {
    const std::string args = setup + " checkpoint:=/tmp/x.ckpt";
    const LaunchConfig root = launch_config("train.launch", args);
    const LaunchConfig empty = launch_config("train.launch", args + " ns:=");
    EXPECT_EQ(empty.params, root.params) << setup;
    EXPECT_EQ(empty.remaps, root.remaps) << setup;
    for (const std::string ns : {"a", "/a/b"}) {
      const LaunchConfig in_ns = launch_config("train.launch", args + " ns:=" + ns);
      const std::string under = ns[0] == '/' ? ns : "/" + ns;
      std::map<std::string, std::string> params;
      for (const auto& [name, value] : root.params) {
        params[global.count(name) ? name : under + name] = value;
      }
      std::map<std::string, std::vector<std::string>> remaps;
      for (const auto& [node, node_remaps] : root.remaps) remaps[under + node] = node_remaps;
      EXPECT_EQ(in_ns.params, params) << setup << " ns:=" << ns << "\n" << in_ns.output;
      EXPECT_EQ(in_ns.remaps, remaps) << setup << " ns:=" << ns << "\n" << in_ns.output;
    }
  }
  LaunchConfig a = launch_config("train.launch", "ns:=a task:=Hopper seed:=3");
  const std::string checkpoint = a.params["/a/ppos_trainer/checkpoint"];
  EXPECT_NE(checkpoint.find("/ppos_Hopper_ppos_3_a.ckpt'"), std::string::npos) << checkpoint;
  EXPECT_EQ(launch_nodes("ppos train.launch ns:=a"),
            (std::set<std::string>{"/a/ppos_sim", "/a/ppos_trainer"}));
  // Split: sim.launch namespace:=NS starts the simulator of train.launch ns:=NS local_sim:=false.
  for (const std::string index : {"", "1"}) {
    // Two simulators on one host share num_threads: 4 gives each sim.launch's 2.
    const std::string sims = index.empty() ? "" : " num_sims:=2";
    LaunchConfig whole = launch_config(
        "train.launch", "ns:=a seed:=7" + sims + (index.empty() ? "" : " num_threads:=4"));
    LaunchConfig split = launch_config("train.launch", "ns:=a seed:=7 local_sim:=false" + sims);
    const LaunchConfig sim = launch_config(
        "sim.launch", "namespace:=a seed:=7" + (index.empty() ? "" : " index:=" + index));
    const std::string name = index.empty() ? "/a/ppos_sim" : "/a/ppos_sim_" + index;
    EXPECT_EQ(node_names(sim), std::set<std::string>{name}) << sim.output;
    for (const auto& [param, value] : sim.params) {
      if (param.rfind(name + "/", 0) != 0) continue;
      EXPECT_EQ(whole.params[param], value) << param;
    }
    EXPECT_EQ(sim.remaps.at(name), whole.remaps[name]);
    EXPECT_FALSE(split.remaps.count(name));
  }
}

// use_sim_time:= sets /use_sim_time (false too: an earlier launch's true does not survive),
// and one simulator of a training publishes /clock: the only one, or simulator 0 of several.
TEST(LaunchFiles, UseSimTimeSetsTheParameterAndOneSimulatorPublishesTheClock) {
  for (const std::string launch :
       {"train.launch", "sim.launch", "watch.launch checkpoint:=/tmp/x.ckpt",
        "evaluate.launch checkpoint:=/tmp/x.ckpt"}) {
    const std::string file = launch.substr(0, launch.find(' '));
    const std::string args = launch.size() > file.size() ? launch.substr(file.size()) : "";
    LaunchConfig off = launch_config(file, args);
    LaunchConfig on = launch_config(file, args + " use_sim_time:=true");
    EXPECT_EQ(off.params["/use_sim_time"], "False") << launch << "\n" << off.output;
    EXPECT_EQ(on.params["/use_sim_time"], "True") << launch << "\n" << on.output;
  }
  for (const std::string mode : {"", " nodelet:=true"}) {
    LaunchConfig one = launch_config("train.launch", "use_sim_time:=true" + mode);
    EXPECT_EQ(one.params["/ppos_sim/publish_clock"], "True") << mode << one.output;
    LaunchConfig three = launch_config("train.launch", "use_sim_time:=true num_sims:=3" + mode);
    EXPECT_EQ(three.params["/ppos_sim_0/publish_clock"], "True") << mode << three.output;
    EXPECT_EQ(three.params["/ppos_sim_1/publish_clock"], "False") << mode << three.output;
    EXPECT_EQ(three.params["/ppos_sim_2/publish_clock"], "False") << mode << three.output;
  }
  EXPECT_EQ(launch_config("sim.launch", "use_sim_time:=true").params["/ppos_sim/publish_clock"],
            "True");
  EXPECT_EQ(launch_config("sim.launch", "use_sim_time:=true index:=0")
                .params["/ppos_sim_0/publish_clock"],
            "True");
  EXPECT_EQ(launch_config("sim.launch", "use_sim_time:=true index:=1")
                .params["/ppos_sim_1/publish_clock"],
            "False");
}

class ShortTraining : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    checkpoint_ = temp_path("short.ckpt");
    // What an earlier launch on this roscore could have left: pinned CPUs and a typo.
    ros::param::set("/ppos_trainer/lockstep_cpu", 0);
    ros::param::set("/ppos_sim/lockstep_cpu", 0);
    ros::param::set("/ppos_sim/worker_cpus", std::vector<int>{1});
    ros::param::set("/ppos_trainer/learnig_rate", 1e-3);
    run_ = roslaunch(kShortRun + "method:=ppos seed:=4 checkpoint:=" + checkpoint_);
  }
  static void TearDownTestSuite() { fs::remove(checkpoint_); }
  static std::string checkpoint_;
  static LaunchResult run_;
};
std::string ShortTraining::checkpoint_;
LaunchResult ShortTraining::run_;

TEST_F(ShortTraining, ParametersLeftByAnEarlierLaunchAreCleared) {
  EXPECT_FALSE(run_.timed_out) << run_.output;
  EXPECT_EQ(run_.status, 0) << run_.output;
  EXPECT_FALSE(ros::param::has("/ppos_trainer/lockstep_cpu"));
  EXPECT_FALSE(ros::param::has("/ppos_sim/lockstep_cpu"));
  EXPECT_FALSE(ros::param::has("/ppos_sim/worker_cpus"));
  EXPECT_FALSE(ros::param::has("/ppos_trainer/learnig_rate"));
  EXPECT_TRUE(ros::param::has("/ppos_trainer/learning_rate"));  // this launch's own
}

// The end of the budget ends the launch as a success: the simulator is told, every process
// ends, roslaunch exits 0, and no "REQUIRED process has died" banner says otherwise.
TEST_F(ShortTraining, TheEndOfTheBudgetEndsTheLaunchAsASuccess) {
  EXPECT_FALSE(run_.timed_out) << run_.output;
  EXPECT_EQ(run_.status, 0) << run_.output;
  EXPECT_TRUE(contains(run_.output, "the budget of 2048 steps is spent")) << run_.output;
  EXPECT_TRUE(contains(run_.output, "says the run is over: the simulator ends")) << run_.output;
  EXPECT_FALSE(contains(run_.output, "REQUIRED process")) << run_.output;
  EXPECT_FALSE(contains(run_.output, "has died")) << run_.output;
  EXPECT_TRUE(fs::is_regular_file(checkpoint_));
}

TEST_F(ShortTraining, ResumeKeepsTheCheckpointsBudgetUnlessAnotherIsGiven) {
  const std::string resume = kTask + "resume:=true checkpoint:=" + checkpoint_ + " ";
  LaunchResult r = roslaunch(resume + "method:=ppos seed:=4");
  EXPECT_FALSE(r.timed_out) << r.output;
  EXPECT_TRUE(contains(r.output, "resuming with the checkpoint's budget of 2048 steps"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "budget 2048 steps")) << r.output;

  r = roslaunch(resume + "method:=ppos seed:=4 total_steps:=3072");
  EXPECT_FALSE(r.timed_out) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "new budget: 3072 steps (total_steps given), the checkpoint's "
                       "was 2048"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "the budget of 3072 steps is spent")) << r.output;
}

TEST_F(ShortTraining, ResumeRefusesAnotherMethodSeedOrAlpha) {
  const std::string resume = kTask + "resume:=true checkpoint:=" + checkpoint_ + " ";
  const LaunchResult r = roslaunch(resume + "method:=ppo seed:=5 alpha:=0.9");
  EXPECT_FALSE(r.timed_out) << r.output;
  EXPECT_TRUE(contains(r.output,
                       "cannot be resumed with other settings (alpha: checkpoint auto, "
                       "parameter 0.9; method: checkpoint ppos, parameter ppo; seed: "
                       "checkpoint 4, parameter 5)"))
      << r.output;
}

// Mistakes in the trainer's parameters stop the launch at start, naming the parameter.
TEST(TrainLaunch, BadTrainerParametersStopTheLaunchAtStart) {
  const std::string config = temp_path("typo.yaml");
  std::ofstream(config) << "learnig_rate: 1.0e-3\n";
  const std::string cpu = temp_path("cpu.yaml");
  std::ofstream(cpu) << "lockstep_cpu: 4096\n";
  const std::string dir = temp_path("a_directory");
  fs::create_directories(dir);
  const std::string checkpoint = " checkpoint:=" + temp_path("bad.ckpt");
  const std::map<std::string, std::string> cases = {
      {"config:=" + config + checkpoint,
       "unknown parameter '/ppos_trainer/learnig_rate' (did you mean 'learning_rate'?)"},
      {"epochs:=-1" + checkpoint, "parameter '/ppos_trainer/epochs' must be >= 0, got -1"},
      {"checkpoint_every:=-1" + checkpoint,
       "parameter '/ppos_trainer/checkpoint_every' must be >= 0, got -1"},
      {"alpha:=-0.5" + checkpoint, "alpha must be a finite number >= 0, got -0.5"},
      {"config:=" + cpu + checkpoint, "parameter '/ppos_trainer/lockstep_cpu': CPU 4096 is not"},
      {"checkpoint:=" + dir, "'" + dir + "' is a directory"}};
  for (const auto& [args, reason] : cases) {
    const LaunchResult r = roslaunch(kShortRun + args);
    EXPECT_FALSE(r.timed_out) << args << " did not end:\n" << r.output;
    EXPECT_TRUE(contains(r.output, reason)) << args << ":\n" << r.output;
    EXPECT_TRUE(contains(r.output, "REQUIRED process [ppos_trainer")) << args << ":\n" << r.output;
  }
  fs::remove(config);
  fs::remove(cpu);
  fs::remove_all(dir);
}

// In one nodelet manager a node that fails at start ends the manager, and so the launch, as
// its executable would: a nodelet's exception alone only logs, and the others wait for it.
TEST(TrainLaunch, ANodeletThatFailsAtStartEndsTheLaunch) {
  const LaunchResult r = roslaunch(
      kShortRun + "nodelet:=true alpha:=-0.5 checkpoint:=" + temp_path("nodelet.ckpt"), 90);
  EXPECT_FALSE(r.timed_out) << "the launch did not end:\n" << r.output;
  EXPECT_TRUE(contains(r.output, "alpha must be a finite number >= 0, got -0.5")) << r.output;
  EXPECT_TRUE(contains(r.output, "REQUIRED process [ppos_manager")) << r.output;
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_launch_files");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
