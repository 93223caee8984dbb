// ripsnav._Mission and ripsnav.StepResult: a mission (coordination/mission/session.hpp) stepped
// from Python. Planning runs without the GIL; warnings are collected and handed to Python after
// each call; Ctrl-C ends the mission `interrupted` (a valid run folder) and raises
// KeyboardInterrupt. After an internal error (geometry/assert.hpp) the session is left
// mid-step, so the mission refuses every further step and finish.
#include <atomic>
#include <mutex>

#include "cli/version.hpp"
#include "coordination/modes/local_planners.hpp"
#include "geometry/assert.hpp"
#include "maps/map_text.hpp"
#include "python/bind_common.hpp"

namespace ripsnav::py_bind {
namespace {

const char* plan_status(PlanStatus s) {
  switch (s) {
    case PlanStatus::Moved:
      return "moved";
    case PlanStatus::FixedPoint:
      return "fixed-point";
    case PlanStatus::Cancelled:
      return "cancelled";
  }
  return "?";
}

// One recorded step, converted lazily: arrays are built when read.
struct PyStep {
  StepResult r;
  int dim = 2;
  py::ssize_t moves() const { return static_cast<py::ssize_t>(r.move_robot.size()); }
};

py::object frontier_of(const std::vector<double>& f, int dim) {
  if (f.empty()) return py::none();
  return readonly_array(f, {dim});
}

py::dict push_dict(FrontierKind kind, const std::vector<double>& frontier, const std::vector<int>& simplex,
                   const std::vector<int>& viewers, const std::vector<int>& path, int tail, int dim) {
  py::dict d;
  d["kind"] = to_string(kind);
  d["frontier"] = frontier_of(frontier, dim);
  d["simplex"] = simplex;
  d["viewers"] = viewers;
  d["path"] = path;
  d["tail"] = tail;
  return d;
}

py::dict metrics_of(const StepResult& r) {
  py::dict d;
  const StepStats& s = r.stats;
  d["compute_ms"] = s.compute_ms;
  d["certify_ms"] = s.certify_ms;
  d["duration_s"] = s.duration_s;
  d["pushes"] = s.pushes;
  d["min_separation"] = s.min_separation;
  d["min_clearance"] = s.min_clearance;
  d["active"] = s.active;
  d["near_goal"] = s.near_goal;
  d["comm_components"] = r.comm_components;
  d["sensing_components"] = r.sensing_components;
  d["motion_components"] = r.motion_components;
  d["num_fences"] = r.num_fences;
  d["candidates_examined"] = r.candidates_examined;
  d["messages"] = r.messages;
  return d;
}

void bind_step(py::module_& m) {
  py::class_<PyStep>(m, "StepResult",
                     "One step of a mission (robot ids throughout). Moves are in execution order: "
                     "push 0's first.")
      .def_property_readonly("step", [](const PyStep& s) { return s.r.step; }, "The step number (1, 2, ...).")
      .def_property_readonly("recorded", [](const PyStep& s) { return s.r.recorded; },
                             "False for the call that found the mission over (nothing ran).")
      .def_property_readonly("status", [](const PyStep& s) { return plan_status(s.r.status); },
                             "moved | fixed-point | cancelled")
      .def_property_readonly("kind", [](const PyStep& s) { return to_string(s.r.kind); },
                             "The frontier kind of push 0: fence | degenerate-1 | degenerate-0 | passage")
      .def_property_readonly("frontier", [](const PyStep& s) { return frontier_of(s.r.frontier, s.dim); },
                             "Push 0's frontier node, float64 (dim,), or None when nothing moved.")
      .def_property_readonly("simplex", [](const PyStep& s) { return s.r.simplex; },
                             "Push 0's fence (or degenerate simplex): robot ids.")
      .def_property_readonly("viewers", [](const PyStep& s) { return s.r.viewers; },
                             "Push 0's simplex robots that see the frontier node.")
      .def_property_readonly("path", [](const PyStep& s) { return s.r.path; }, "tail -> head")
      .def_property_readonly("tail", [](const PyStep& s) { return s.r.tail; }, "Push 0's tail robot, -1 if none.")
      .def_property_readonly("bridge", [](const PyStep& s) { return s.r.bridge; },
                             "A bridge step (README, Bridge).")
      .def_property_readonly("pushes", [](const PyStep& s) {
        py::list l;
        if (s.r.pushes == 0) return l;
        l.append(push_dict(s.r.kind, s.r.frontier, s.r.simplex, s.r.viewers, s.r.path, s.r.tail, s.dim));
        for (const auto& p : s.r.later)
          l.append(push_dict(p.kind, p.frontier, p.simplex, p.viewers, p.path, p.tail, s.dim));
        return l;
      }, "Every push of the step as a dict (kind, frontier, simplex, viewers, path, tail).")
      .def_property_readonly("move_robot", [](const PyStep& s) { return readonly_ints(s.r.move_robot, {s.moves()}); },
                             "int64 (k,): the robot of each move.")
      .def_property_readonly("move_from", [](const PyStep& s) { return readonly_array(s.r.move_from, {s.moves(), s.dim}); },
                             "float64 (k, dim)")
      .def_property_readonly("move_to", [](const PyStep& s) { return readonly_array(s.r.move_to, {s.moves(), s.dim}); },
                             "float64 (k, dim)")
      .def_property_readonly("move_push", [](const PyStep& s) { return readonly_ints(s.r.move_push, {s.moves()}); },
                             "int64 (k,): which push each move belongs to.")
      .def_property_readonly("t_start", [](const PyStep& s) { return readonly_array(s.r.move_t_start, {s.moves()}); },
                             "float64 (k,): the schedule, seconds from the step's start.")
      .def_property_readonly("t_end", [](const PyStep& s) { return readonly_array(s.r.move_t_end, {s.moves()}); },
                             "float64 (k,)")
      .def_property_readonly("metrics", [](const PyStep& s) { return metrics_of(s.r); },
                             "The step's statistics (steps.csv's columns and more).")
      .def("__repr__", [](const PyStep& s) {
        return "<ripsnav.StepResult step " + std::to_string(s.r.step) + ": " + plan_status(s.r.status) +
               ", " + std::to_string(s.moves()) + " moves>";
      });
}

// The mission and what Python needs around it.
class PyMission {
 public:
  PyMission(Scenario s, const std::optional<std::string>& mode, const std::optional<std::string>& out,
            bool certify, int trajectory_every, const NetworkOptions& net) {
    if (mode) {
      if (*mode == "dds")
        throw InputError("mode",
                         "mode dds is not supported from Python: its agents are separate "
                         "processes; run `ripsnav run --mode dds` and read the run folder with "
                         "ripsnav.read_run()");
      if (*mode != "centralized" && *mode != "decentralized")
        throw InputError("mode", "expected centralized or decentralized, got " + maptext::quote(*mode));
      s.mode = *mode == "centralized" ? PlannerMode::Centralized : PlannerMode::Decentralized;
    }
    check_mode(s);
    if (trajectory_every < 0) throw InputError("trajectory_every", "expected an integer >= 0");
    SessionOptions o;
    o.out = out.value_or("");
    o.certify = certify;
    o.trajectory_every = trajectory_every;
    o.version = cli::version();
    o.interrupt = &interrupt_;
    o.on_warning = [this](const std::string& w) {
      const std::lock_guard<std::mutex> lock(mu_);
      pending_.push_back(w);
    };
    py::gil_scoped_release nogil;
    session_ = std::make_unique<Session>(open_session(s, o, net));
  }

  Session& session() { return *session_; }
  int dim() const { return session_->dim(); }

  // Hands the collected warnings to Python's warnings module (GIL held).
  void flush_warnings() {
    std::vector<std::string> w;
    {
      const std::lock_guard<std::mutex> lock(mu_);
      w.swap(pending_);
    }
    if (w.empty()) return;
    py::object warn = py::module_::import("warnings").attr("warn");
    for (const auto& line : w) {
      warnings_.push_back(line);
      warn(line, py::module_::import("builtins").attr("RuntimeWarning"), 2);
    }
  }
  const std::vector<std::string>& warnings() const { return warnings_; }

  PyStep step() {
    StepResult r;
    guarded([&] {
      py::gil_scoped_release nogil;
      r = session_->step();
    });
    flush_warnings();
    return PyStep{std::move(r), dim()};
  }

  // Runs f on the session; an InternalError marks the mission unusable, then propagates.
  template <class F>
  void guarded(F&& f) {
    check_usable();
    try {
      f();
    } catch (const InternalError& e) {
      broken_ = e.what();
      throw;
    }
  }
  void check_usable() const {
    if (!broken_.empty())
      throw std::runtime_error("this Mission is unusable after an internal error (" + broken_ +
                               "); start a new one");
  }

  // Steps to the end (or max_steps more, or until callback returns False), then finish(). Any
  // exception (Ctrl-C's KeyboardInterrupt, the callback's own) ends the mission `interrupted`
  // first, so that its run folder is complete.
  void run(std::optional<long long> max_steps, const py::object& callback) {
    check_usable();
    try {
      for (long long k = 0; (!max_steps || k < *max_steps) && !session_->done(); ++k) {
        PyStep s = step();
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (callback.is_none()) continue;
        const py::object keep = callback(std::move(s));
        if (!keep.is_none() && !keep.cast<bool>()) {
          session_->stop();
          break;
        }
      }
    } catch (...) {
      if (broken_.empty()) end_interrupted();  // a broken session is not finished
      throw;
    }
    finish();
  }

  void finish() {
    guarded([&] {
      py::gil_scoped_release nogil;
      session_->finish();
    });
    flush_warnings();
  }

 private:
  void end_interrupted() {
    session_->stop();
    guarded([&] {
      py::gil_scoped_release nogil;
      session_->finish();
    });
  }

  std::atomic<bool> interrupt_{false};
  std::mutex mu_;
  std::vector<std::string> pending_, warnings_;
  std::unique_ptr<Session> session_;
  std::string broken_;  // the internal error's what(), once one happened
};

}  // namespace

void bind_mission(py::module_& m) {
  bind_step(m);
  py::class_<PyMission>(m, "_Mission")
      .def(py::init([](const Scenario& s, std::optional<std::string> mode, std::optional<std::string> out,
                       bool certify, int trajectory_every, std::string latency, double loss, double dup,
                       std::string consensus) {
             auto m = std::make_unique<PyMission>(s, mode, out, certify, trajectory_every,
                                                  NetworkOptions{latency, loss, dup, consensus});
             m->flush_warnings();  // the scenario's (placement, map notes)
             return m;
           }),
           py::arg("scenario"), py::arg("mode"), py::arg("out"), py::arg("certify"),
           py::arg("trajectory_every"), py::arg("latency"), py::arg("loss"), py::arg("dup"),
           py::arg("consensus"))
      .def("step", &PyMission::step)
      .def("_step_native",
           [](PyMission& m) {
             bool recorded = false;
             m.guarded([&] {
               py::gil_scoped_release nogil;
               recorded = m.session().step().recorded;
             });
             return recorded;
           },
           "One step with no Python result (the overhead benchmark's reference).")
      .def("run", &PyMission::run, py::arg("max_steps"), py::arg("callback"))
      .def("_internal_error_for_tests",
           [](PyMission& m) { m.guarded([] { RIPSNAV_ASSERT(false, "mission test hook"); }); },
           "Test hook, not API: fails RIPSNAV_ASSERT inside the mission's guard, as a step that "
           "breaks an invariant would, so the tests can check the mission refuses to go on.")
      .def("finish", &PyMission::finish)
      .def("summary_json", [](PyMission& m) { return m.session().summary_json(); })
      .def_property_readonly("warnings", &PyMission::warnings)
      .def_property_readonly("dim", &PyMission::dim)
      .def_property_readonly("robots", [](PyMission& m) { return m.session().robots(); })
      .def_property_readonly("step_count", [](PyMission& m) { return m.session().step_count(); })
      .def_property_readonly("done", [](PyMission& m) { return m.session().done(); })
      .def_property_readonly("status", [](PyMission& m) -> std::string {
        return m.session().done() ? to_string(m.session().status()) : "running";
      })
      .def_property_readonly("positions", [](PyMission& m) {
        return readonly_array(m.session().positions(), {m.session().robots(), m.dim()});
      })
      .def_property_readonly("active", [](PyMission& m) {
        const auto st = m.session().states();
        py::array_t<bool> a(static_cast<py::ssize_t>(st.size()));
        for (std::size_t i = 0; i < st.size(); ++i) a.mutable_data()[i] = st[i] == RobotState::Active;
        a.attr("flags").attr("writeable") = false;
        return a;
      })
      .def_property_readonly("goal", [](PyMission& m) {
        const std::vector<double> g = m.session().goal();
        return readonly_array(g, {static_cast<py::ssize_t>(g.size())});
      })
      .def_property_readonly("goal_radius", [](PyMission& m) { return m.session().goal_radius(); })
      .def_property_readonly("dir", [](PyMission& m) -> py::object {
        if (m.session().dir().empty()) return py::none();
        return py::str(m.session().dir());
      })
      .def_property_readonly("scenario", [](PyMission& m) { return m.session().scenario(); });
}

}  // namespace ripsnav::py_bind
