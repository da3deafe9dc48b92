#pragma once
// Macro-actions: an extension point, like robot types. A macro-action kind is
//   - an initiation test, from the observation alone (so a learner can mask from it);
//   - a goal: start() sets what the robot moves to (a site, or a point within a radius), or
//     holds it still for a time;
//   - termination tests: the hooks the simulator calls when the goal is reached, a wait has
//     elapsed, or a victim it relies on is claimed, picked up or dies; any of them may end it;
//   - what it does on completion: pick a victim up, deliver what it carries, record events,
//     then end() with a reason (the robot decides again at once).
// Every macro-action also ends at the scenario's timeout. A kind is immutable and shared by
// every robot, episode and thread; the per-robot state of a running macro-action is the
// simulator's MacroActionState, reset at each start.
//
// Kinds register themselves by id in the MacroActionRegistry (macro_action_kind_registry.hpp) from
// their own source file (models/macro_action_kinds/<id>.cpp for the built-in ones, or a robot
// type's file); a robot type lists the macro-actions it offers, in index order, as
// MacroAction values (a kind and its parameter).
// What it implements is defined in docs/sar-domain.md ("Macro-actions and initiation sets").
#include <span>
#include <string>

#include "models/event_record.hpp"
#include "models/motion/geometry.hpp"
#include "models/observation.hpp"

namespace models {

class RobotType;
struct Scenario;
struct Victim;
using motion::Vec2;

// The running macro-action's state for one robot, free for its kind's use.
struct MacroActionState {
  int stage = 0;            // the kind's own phase (e.g. going for a victim, picking it up)
  int site = -1;            // a site it works at
  int victim = -1;          // the victim it is about; the macro_action_end record reports it
  int claimed_victim = -1;  // a victim it holds exclusively: claimed_by_other() is true for it
};

// What a running macro-action sees and does, for its robot, at the current time.
class MacroActionContext {
 public:
  // ---- what it sees
  virtual int robot() const = 0;
  virtual const RobotType& type() const = 0;
  virtual const Scenario& scenario() const = 0;
  virtual double now() const = 0;
  virtual int parameter() const = 0;                // the MacroAction's parameter (its kind names it)
  virtual const Observation& observation() const = 0;  // at the decision that started it
  virtual Vec2 position() = 0;                      // the robot's position now
  virtual bool inside(int site) = 0;                // whether the robot is inside the site now
  virtual bool moving() const = 0;                  // has a motion goal (set by move_to_*)
  virtual std::span<const int> carrying() const = 0;
  virtual std::span<const Victim> victims() const = 0;
  virtual bool claimed_by_other(int victim) const = 0;
  virtual MacroActionState& state() = 0;

  // ---- goals: one at a time; the robot's inputs change at its next control tick
  // Towards the site's centre; on_goal() when it enters the site (a site_entry record, and
  // the robot senses the site), a guard crossing.
  virtual void move_to_site(int site) = 0;
  // Towards the point; on_goal() when within `radius` of it (a guard crossing).
  virtual void move_to_point(const Vec2& point, double radius) = 0;
  // No goal: it stays where it is, as well as its dynamics allow.
  virtual void stop() = 0;
  // on_timer(tag) after `duration` (one wait at a time); cancel_wait() drops it.
  virtual void wait(double duration, int tag) = 0;
  virtual void cancel_wait() = 0;

  // ---- effects
  virtual void pick_up(int victim) = 0;  // carried from now on (a pickup record)
  virtual void deliver_carried() = 0;    // every carried victim is saved: +1 each (delivery records)
  virtual void record(EventKind kind, int victim = -1, int site = -1) = 0;  // when recording
  // Tells the other robots' macro-actions that this robot has started picking `victim` up
  // (on_victim_claimed), or every robot's that it is gone: picked up (on_victim_gone).
  virtual void victim_claimed(int victim) = 0;
  virtual void victim_gone(int victim) = 0;
  // Ends the macro-action (a macro_action_end record); the robot decides again now.
  virtual void end(EndReason reason) = 0;

  // The steps kinds share, built on these calls, are in models/macro_action_kinds/steps.hpp.

 protected:
  ~MacroActionContext() = default;
};

class MacroActionKind {
 public:
  // `parameter_name` says what the one integer parameter of its macro-actions is (e.g. "site",
  // "seconds"); empty when the kind takes none.
  explicit MacroActionKind(std::string id, std::string parameter_name = {})
      : id_(std::move(id)), parameter_name_(std::move(parameter_name)) {}
  virtual ~MacroActionKind() = default;
  const std::string& id() const { return id_; }  // the registry's name, e.g. "go_to_site"
  const std::string& parameter_name() const { return parameter_name_; }
  // For traces and logs. Default: the id, with the parameter by name when the kind takes
  // one: "wait(seconds=5)". The paper's kinds keep their own: "GoToSite(3)", "PickUp".
  virtual std::string label(int parameter) const;

  // The initiation test.
  virtual bool initiable(const Observation& o, const RobotType& type, int parameter) const = 0;
  // Starts: sets a goal or a wait (or ends at once).
  virtual void start(MacroActionContext& c) const = 0;
  // Termination tests and completion.
  virtual void on_goal(MacroActionContext&) const {}
  virtual void on_timer(MacroActionContext&, int /*tag*/) const {}
  // Another robot has started picking `victim` up.
  virtual void on_victim_claimed(MacroActionContext&, int /*victim*/) const {}
  // `victim` was picked up (by anyone) or died.
  virtual void on_victim_gone(MacroActionContext&, int /*victim*/) const {}
  // A victim this robot carried died (it is no longer in carrying()).
  virtual void on_carried_victim_died(MacroActionContext&, int /*victim*/) const {}

 private:
  std::string id_;
  std::string parameter_name_;
};

// One macro-action a robot type offers: a kind and its parameter.
struct MacroAction {
  const MacroActionKind* kind = nullptr;
  // What kind->parameter_name() says: the target site of go_to_site, the seconds of a wait;
  // unused (0) by kinds that take none.
  int parameter = 0;
  bool is(const char* id) const { return kind->id() == id; }
};

inline std::string macro_action_name(const MacroAction& m) { return m.kind->label(m.parameter); }

}  // namespace models
