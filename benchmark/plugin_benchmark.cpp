// The plugin's update() against plain JTC's on the same fake gripper, in one run (Google
// Benchmark, manual timing of update() alone, 100,000 cycles per case back to back, tail
// percentiles). Run it on a quiet machine: the tail counts every interrupt and every other
// process that lands in update(), and a longer update() is hit more often. Needs a
// ROS master with the parameters of test/ros/jtc_equivalence.test: run it through
// tools/run_plugin_benchmark.sh.
#include <benchmark/benchmark.h>
#include <ros/ros.h>

#include <dirent.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>
#include <thread>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "tactile_grasp_controller/ros/fake_gripper_hw.h"
#include "tactile_grasp_controller/ros/tactile_grasp_controller.h"
#include "testable_controllers.h"

namespace tgc = tactile_grasp_controller;

namespace {

using tgc_ros_test::TestableJtc;
using tgc_ros_test::TestableTactile;

trajectory_msgs::JointTrajectory::Ptr closing(double left, double right) {
  auto msg = boost::make_shared<trajectory_msgs::JointTrajectory>();
  msg->joint_names = {"gripper_left_finger_joint", "gripper_right_finger_joint"};
  trajectory_msgs::JointTrajectoryPoint point;
  point.positions = {left, right};
  point.time_from_start = ros::Duration(2.0);
  msg->points = {point};
  return msg;
}

// SCHED_FIFO (priority 80) and locked memory for the calling thread while it lives; without
// the permission (not root, no rtprio limit) it changes nothing and says so in `active`.
// The timed thread also gets the last core to itself: every other thread of the process (the
// controllers' publishers, ROS's) is moved to the other cores, as a
// real-time deployment isolates its control core.
struct RealTimeSection {
  int policy = SCHED_OTHER;
  sched_param previous{};
  bool active = false;
  RealTimeSection() {
    const int cores = static_cast<int>(std::thread::hardware_concurrency());
    if (cores > 1) {
      cpu_set_t control, others;
      CPU_ZERO(&control);
      CPU_ZERO(&others);
      CPU_SET(cores - 1, &control);
      for (int c = 0; c < cores - 1; ++c) CPU_SET(c, &others);
      const pid_t self = static_cast<pid_t>(syscall(SYS_gettid));
      if (DIR* tasks = opendir("/proc/self/task")) {
        while (const dirent* entry = readdir(tasks)) {
          const pid_t tid = static_cast<pid_t>(std::atoi(entry->d_name));
          if (tid > 0 && tid != self) sched_setaffinity(tid, sizeof(others), &others);
        }
        closedir(tasks);
      }
      sched_setaffinity(0, sizeof(control), &control);
    }
    pthread_getschedparam(pthread_self(), &policy, &previous);
    sched_param fifo{};
    fifo.sched_priority = 80;
    active = pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) == 0;
    if (active) mlockall(MCL_CURRENT | MCL_FUTURE);
  }
  ~RealTimeSection() {
    if (!active) return;
    munlockall();
    pthread_setschedparam(pthread_self(), policy, &previous);
  }
};

// p50, p99, p99.9 and max of the cycle times (us), as the benchmark's counters.
void reportTail(benchmark::State& state, std::vector<double>& samples) {
  std::sort(samples.begin(), samples.end());
  auto at = [&](double q) {
    return samples[std::min(samples.size() - 1, static_cast<std::size_t>(q * samples.size()))];
  };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["p999_us"] = at(0.999);
  state.counters["max_us"] = samples.back();
}

// What the controller is doing while it is timed.
enum Phase : int {
  kFollowing = 0,     // no object: phase I throughout
  kOneContact = 1,    // only the left finger closes onto the offset tape roll: phase II
  kForceControl = 2,  // both fingers on the tape roll: phase III
};

// Runs `Controller` on a fresh fake gripper in `phase` and times update() alone, every cycle,
// reporting the tail of the distribution (p50, p99, p99.9, max) as counters in microseconds.
template <typename Controller>
void runCycles(benchmark::State& state, const char* ns) {
  const auto phase = static_cast<Phase>(state.range(0));
  tgc::core::PlantConfig config;
  config.with_object = phase != kFollowing;
  config.object.offset = 0.012;  // towards the left finger
  tgc::ros_glue::FakeGripperHW hw(config, 0.044);
  Controller controller;
  ros::NodeHandle root, nh(ns);
  controller_interface::ControllerBase::ClaimedResources claimed;
  if (!controller.initRequest(&hw, root, nh, claimed)) {
    state.SkipWithError("init failed: are the parameters on the server?");
    return;
  }
  ros::Time time(1000.0);
  const ros::Time plant_zero = time;
  const ros::Duration period(0.001);
  controller.startRequest(time);
  controller.trajectoryCommandCB(phase == kOneContact ? closing(0.0, 0.044) : closing(0.0, 0.0));
  double last_stamp = -1.0;
  // Arg 1 (cold): before each timed cycle, 32 MB are written (every cache line of 8,192 pages),
  // which empties the caches and the TLBs as an exit to the host or another process does.
  std::vector<char> evict;
  auto cycle = [&]() {
    hw.read();
    if constexpr (std::is_same_v<Controller, TestableTactile>) {
      const auto& sample = hw.plant().sample(0);
      if (sample.stamp > last_stamp) {
        last_stamp = sample.stamp;
        auto msg = boost::make_shared<tgc::TactileForces>();
        msg->header.stamp = plant_zero + ros::Duration(sample.stamp);
        msg->names = {"left", "right"};
        msg->forces = {hw.plant().sample(0).force, hw.plant().sample(1).force};
        controller.tactileCallback(msg);
      }
    }
    for (std::size_t i = 0; i < evict.size(); i += 64) evict[i] += 1;
    benchmark::ClobberMemory();
    const auto start = std::chrono::steady_clock::now();
    controller.update(time, period);
    const auto stop = std::chrono::steady_clock::now();
    hw.write(period.toSec());
    time += period;
    return std::chrono::duration<double>(stop - start).count();
  };
  // Timed as a real-time control loop runs on a robot: this thread (not the controller's
  // helper threads, started in init) at SCHED_FIFO with its memory locked, where permitted.
  const RealTimeSection real_time;
  state.counters["sched_fifo"] = real_time.active;
  for (int i = 0; i < 5000; ++i) cycle();  // into the steady phase
  if (state.range(1) != 0) evict.resize(32u << 20);
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(state.max_iterations));
  for (auto _ : state) {
    const double seconds = cycle();
    state.SetIterationTime(seconds);
    samples.push_back(seconds * 1e6);
  }
  // TGC_BENCH_DUMP=prefix: every cycle's time (us), in order, for finding what the slow cycles
  // have in common (their period, their phase within the sample and publishing periods).
  if (const char* prefix = std::getenv("TGC_BENCH_DUMP")) {
    std::ofstream out(std::string(prefix) + ns + "_" + std::to_string(state.range(0)) + ".txt",
                      std::ios::app);
    for (const double us : samples) out << us << "\n";
  }
  reportTail(state, samples);
}

void BM_JtcUpdate(benchmark::State& state) { runCycles<TestableJtc>(state, "plain_jtc"); }

// The control: a busy wait of a fixed length (ns), timed and reported the same way. Its tail is
// what this machine adds to any cycle of that length, whatever the code.
void BM_BusyWait(benchmark::State& state) {
  const RealTimeSection real_time;
  const auto length = std::chrono::nanoseconds(state.range(0));
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(state.max_iterations));
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < length) {
    }
    const auto stop = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(stop - start).count();
    state.SetIterationTime(seconds);
    samples.push_back(seconds * 1e6);
  }
  reportTail(state, samples);
}
// The second control: a cycle that reads and writes `bytes` of its own memory (one cache line
// each, in a shuffled order, so that nothing is prefetched) and nothing else. It is as long as
// the plugin's cycle and touches memory as the plugin does; its tail is what this machine adds
// to such a cycle, whatever the code. (On a virtual machine an exit to the host can empty the
// caches, which a busy wait does not notice.)
void BM_MemoryWalk(benchmark::State& state) {
  const auto lines = static_cast<std::size_t>(state.range(0)) / 64;
  struct alignas(64) Line {
    std::size_t next;
    double value;
  };
  std::vector<Line> memory(lines);
  std::vector<std::size_t> order(lines);
  for (std::size_t i = 0; i < lines; ++i) order[i] = i;
  std::uint64_t seed = 12345;
  for (std::size_t i = lines - 1; i > 0; --i) {  // a fixed shuffle (xorshift)
    seed ^= seed << 13, seed ^= seed >> 7, seed ^= seed << 17;
    std::swap(order[i], order[seed % (i + 1)]);
  }
  for (std::size_t i = 0; i < lines; ++i) memory[order[i]].next = order[(i + 1) % lines];
  const RealTimeSection real_time;
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(state.max_iterations));
  std::size_t at = order[0];
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < lines; ++i) {
      memory[at].value += 1.0;
      at = memory[at].next;
    }
    const auto stop = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(stop - start).count();
    state.SetIterationTime(seconds);
    samples.push_back(seconds * 1e6);
  }
  benchmark::DoNotOptimize(memory.data());
  reportTail(state, samples);
}

void BM_PluginUpdate(benchmark::State& state) {
  runCycles<TestableTactile>(state, "tactile_controller");
}
// Arg: 0 phase I (no object), 1 phase II (one finger on the object), 2 phase III (both).
// 100,000 timed cycles each, 5 repetitions (the medians are reported), plain JTC first, in the
// same run.
BENCHMARK(BM_BusyWait)
    ->Arg(200)
    ->Arg(500)
    ->UseManualTime()
    ->Iterations(100000)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MemoryWalk)
    ->Arg(12288)  // about as long as the plugin's phase-III cycle
    ->UseManualTime()
    ->Iterations(100000)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMicrosecond);
// The three phases, timed warm (Arg 1 = 0: 100,000 cycles, 5 repetitions) or cold (Arg 1 = 1:
// each timed cycle right after the caches and TLBs were emptied; 2,000 cycles, 3 repetitions).
template <int kCold>
void phases(benchmark::internal::Benchmark* b) {
  for (const int phase : {kFollowing, kOneContact, kForceControl}) b->Args({phase, kCold});
  b->UseManualTime()
      ->Iterations(kCold ? 2000 : 100000)
      ->Repetitions(kCold ? 3 : 5)
      ->ReportAggregatesOnly(true)
      ->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_JtcUpdate)->Apply(phases<0>);
BENCHMARK(BM_PluginUpdate)->Apply(phases<0>);
BENCHMARK(BM_JtcUpdate)->Apply(phases<1>);
BENCHMARK(BM_PluginUpdate)->Apply(phases<1>);

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "plugin_benchmark");
  ros::NodeHandle nh;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
