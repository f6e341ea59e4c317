// plan() on several threads at once (planner/plan.hpp, "Threads"): four different problems, each
// with its default options, planned serially, then all four at once on four threads, in several
// rounds. Every concurrent result must be IDENTICAL to the serial one: the statuses, T bit for bit,
// the knots, the sampled path, the bound and the validation numbers (only wall-clock times differ).
// Also the counted quiet scope of OMPL's process-wide output handler (planner/ompl/, in the OMPL
// module) under overlapping scopes.
#include "planner/ompl_module_detail.hpp"
#include "planner/plan.hpp"
#include "planner/sampling.hpp"
#include "problems/problem.hpp"

#include <gtest/gtest.h>
#include <ompl/util/Console.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <vector>

using namespace symdock;

namespace {

const std::array<const char*, 4> kProblems = {"matunaga_four_link", "five_link_odd", "fold_four_link", "blocked_four_link"};
constexpr int kConcurrentRounds = 5;

DockingProblem load(const std::string& name) { return loadProblem(std::string(SYMDOCK_PROBLEMS_DIR) + "/" + name + ".yaml"); }

void expectSameMatrix(const MatX& a, const MatX& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  EXPECT_TRUE(a == b) << what << " differ";
}

void expectSameTrajectory(const Trajectory& a, const Trajectory& b) {
  ASSERT_EQ(a.empty(), b.empty());
  if (a.empty()) return;
  EXPECT_EQ(a.duration(), b.duration());
  expectSameMatrix(a.times(), b.times(), "knot times");
  expectSameMatrix(a.knotPositions(), b.knotPositions(), "knot positions");
  expectSameMatrix(a.knotVelocities(), b.knotVelocities(), "knot velocities");
  expectSameMatrix(a.knotAccelerations(), b.knotAccelerations(), "knot accelerations");
}

/// Everything but the wall-clock times (and the sampling message, which reports one).
void expectIdentical(const PlanResult& a, const PlanResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_TRUE(a.q_start == b.q_start);
  EXPECT_TRUE(a.planned_window == b.planned_window);
  EXPECT_EQ(a.window_replans, b.window_replans);
  EXPECT_EQ(a.retime_factor, b.retime_factor);
  EXPECT_EQ(a.retime_replans, b.retime_replans);
  EXPECT_EQ(a.resolved_all_pairs, b.resolved_all_pairs);
  EXPECT_EQ(a.resolved_torque_rows, b.resolved_torque_rows);

  ASSERT_EQ(a.sampling.has_value(), b.sampling.has_value());
  if (a.sampling) {
    const SamplingResult &s = *a.sampling, &t = *b.sampling;
    EXPECT_EQ(s.status, t.status);
    EXPECT_EQ(s.planner, t.planner);
    EXPECT_EQ(s.goal_states, t.goal_states);
    EXPECT_EQ(s.path_length, t.path_length);
    EXPECT_TRUE(s.goal == t.goal);
    EXPECT_EQ(s.goal_time, t.goal_time);
    EXPECT_TRUE(s.goal_position == t.goal_position);
    ASSERT_EQ(s.path.size(), t.path.size());
    for (std::size_t k = 0; k < s.path.size(); ++k) EXPECT_TRUE(s.path[k] == t.path[k]) << "waypoint " << k;
  }

  ASSERT_EQ(a.bound.has_value(), b.bound.has_value());
  if (a.bound) {
    EXPECT_EQ(a.bound->status, b.bound->status);
    EXPECT_EQ(a.bound->value, b.bound->value);
    EXPECT_EQ(a.bound->scope, b.bound->scope);
    EXPECT_EQ(a.bound->boxes, b.bound->boxes);
  }

  ASSERT_EQ(a.optimization.has_value(), b.optimization.has_value());
  if (a.optimization) {
    const OptimizationResult &o = *a.optimization, &p = *b.optimization;
    EXPECT_EQ(o.status, p.status);
    EXPECT_EQ(o.message, p.message);
    EXPECT_EQ(o.ipopt_status, p.ipopt_status);
    EXPECT_EQ(o.iterations, p.iterations);
    EXPECT_EQ(o.duration, p.duration);
    EXPECT_EQ(o.objective, p.objective);
    EXPECT_EQ(o.max_constraint_violation, p.max_constraint_violation);
    EXPECT_EQ(o.min_clearance, p.min_clearance);
    EXPECT_EQ(o.peak_torque, p.peak_torque);
    EXPECT_EQ(o.contact.normal_speed, p.contact.normal_speed);
    EXPECT_EQ(o.contact.impulse, p.contact.impulse);
    expectSameTrajectory(o.trajectory, p.trajectory);
  }

  ASSERT_EQ(a.validation.has_value(), b.validation.has_value());
  if (a.validation) {
    const ValidationResult &v = *a.validation, &w = *b.validation;
    EXPECT_EQ(v.status, w.status);
    EXPECT_EQ(v.message, w.message);
    EXPECT_EQ(v.time, w.time);
    EXPECT_EQ(v.final_error, w.final_error);
    EXPECT_EQ(v.normal_speed, w.normal_speed);
    EXPECT_EQ(v.tangential_speed, w.tangential_speed);
    EXPECT_EQ(v.impulse, w.impulse);
    EXPECT_EQ(v.min_clearance, w.min_clearance);
    EXPECT_EQ(v.max_model_deviation, w.max_model_deviation);
    EXPECT_EQ(v.frame_rotation, w.frame_rotation);
    EXPECT_EQ(v.max_tracking_error, w.max_tracking_error);
    EXPECT_EQ(v.min_sigma, w.min_sigma);
    EXPECT_EQ(v.samples, w.samples);
    EXPECT_EQ(v.damped_samples, w.damped_samples);
    EXPECT_EQ(v.rate_limited_samples, w.rate_limited_samples);
    EXPECT_EQ(v.t, w.t);
    EXPECT_EQ(v.base_attitude, w.base_attitude);
    EXPECT_EQ(v.end_a, w.end_a);
  }

  ASSERT_EQ(a.resolved_rate.has_value(), b.resolved_rate.has_value());
  if (a.resolved_rate) {
    EXPECT_EQ(a.resolved_rate->status, b.resolved_rate->status);
    EXPECT_EQ(a.resolved_rate->time, b.resolved_rate->time);
    EXPECT_EQ(a.resolved_rate->final_error, b.resolved_rate->final_error);
    EXPECT_EQ(a.resolved_rate->min_clearance, b.resolved_rate->min_clearance);
  }
}

}  // namespace

TEST(PlanThreads, ConcurrentPlansEqualTheSerialOnes) {
  std::vector<DockingProblem> problems;
  for (const char* name : kProblems) problems.push_back(load(name));
  const PlanOptions options;  // the defaults, shared read-only by every thread

  std::vector<PlanResult> serial;
  for (const DockingProblem& p : problems) serial.push_back(plan(p, options));
  // The four problems do not all end the same way, and the pipeline ran on each.
  for (std::size_t i = 0; i < problems.size(); ++i) {
    std::printf("[%s] %s: %s\n", kProblems[i], toString(serial[i].status), serial[i].message.c_str());
    EXPECT_TRUE(serial[i].sampling.has_value()) << kProblems[i];
  }

  for (int round = 0; round < kConcurrentRounds; ++round) {
    std::vector<PlanResult> concurrent(problems.size());
    std::vector<std::exception_ptr> errors(problems.size());
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < problems.size(); ++i) {
      threads.emplace_back([&, i] {
        try {
          concurrent[i] = plan(problems[i], options);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      });
    }
    for (std::thread& t : threads) t.join();
    for (std::size_t i = 0; i < problems.size(); ++i) {
      SCOPED_TRACE(std::string(kProblems[i]) + ", concurrent round " + std::to_string(round + 1));
      ASSERT_FALSE(errors[i]) << "plan() threw";
      expectIdentical(serial[i], concurrent[i]);
    }
  }
}

// One IpoptSolver per thread, reused across that thread's plans (PlanOptions::solver): the same
// results as with a solver per plan, and the solvers are destroyed on their own threads.
TEST(PlanThreads, ConcurrentPlansWithAReusedSolverPerThread) {
  std::vector<DockingProblem> problems;
  for (const char* name : kProblems) problems.push_back(load(name));
  std::vector<PlanResult> serial;
  for (const DockingProblem& p : problems) serial.push_back(plan(p));

  std::vector<std::vector<PlanResult>> results(problems.size());
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    threads.emplace_back([&, i] {
      IpoptSolver solver;
      PlanOptions o;
      o.solver = &solver;
      // Every problem on every thread, each thread in a different order.
      for (std::size_t k = 0; k < problems.size(); ++k) {
        const std::size_t j = (i + k) % problems.size();
        results[i].push_back(plan(problems[j], o));
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < problems.size(); ++i) {
    for (std::size_t k = 0; k < problems.size(); ++k) {
      const std::size_t j = (i + k) % problems.size();
      SCOPED_TRACE(std::string(kProblems[j]) + " on thread " + std::to_string(i));
      expectIdentical(serial[j], results[i][k]);
    }
  }
}

// Scopes that close in another order than they opened (as on several threads): OMPL stays silenced
// until the last one closes, which restores the handler the first one found.
TEST(PlanThreads, QuietScopesAreCounted) {
  // The module's QuietOmpl through OmplModule::quietScope; this program links OMPL for its console
  // (tests/CMakeLists.txt), the one the module's libompl is.
  class QuietOmpl {
   public:
    explicit QuietOmpl(bool on) : on_(on) {
      if (on_) ompl_module::omplModule().quietScope(true);
    }
    ~QuietOmpl() {
      if (on_) ompl_module::omplModule().quietScope(false);
    }
    QuietOmpl(const QuietOmpl&) = delete;
    QuietOmpl& operator=(const QuietOmpl&) = delete;

   private:
    bool on_;
  };
  ompl::msg::OutputHandler* const before = ompl::msg::getOutputHandler();
  ompl::msg::OutputHandlerSTD mine;
  ompl::msg::useOutputHandler(&mine);
  {
    std::optional<QuietOmpl> a(std::in_place, true), b(std::in_place, true);
    const QuietOmpl loud(false);  // no effect
    EXPECT_EQ(ompl::msg::getOutputHandler(), nullptr);
    a.reset();  // the first to open closes first: still silenced
    EXPECT_EQ(ompl::msg::getOutputHandler(), nullptr);
    b.reset();
    EXPECT_EQ(ompl::msg::getOutputHandler(), &mine);
  }
  // Many threads opening and closing scopes at once.
  std::atomic<bool> go{false};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&go] {
      while (!go.load()) std::this_thread::yield();
      for (int k = 0; k < 2000; ++k) {
        const QuietOmpl quiet(true);
        if (ompl::msg::getOutputHandler() != nullptr) ADD_FAILURE() << "OMPL not silenced inside a quiet scope";
      }
    });
  }
  go = true;
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(ompl::msg::getOutputHandler(), &mine);
  ompl::msg::useOutputHandler(before);
}
