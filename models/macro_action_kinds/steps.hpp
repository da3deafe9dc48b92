#pragma once
// Steps that macro-action kinds share, built on MacroActionContext's calls alone: the paper's
// PickUp and GoToMuster (pick_up.cpp, go_to.cpp) and kinds of other projects (the test rover's
// Fetch, tests/consumer/rover.cpp) use them. They live here, not in macro_action_kind.hpp, because
// they need the robot type's traits, the victims and the scenario, which macro_action_kind.hpp's
// users (robot_type.hpp among them) must not depend on. The pick-up and drop-off timings are
// those of docs/sar-domain.md ("Macro-actions and initiation sets").
#include "models/macro_action_kind.hpp"

namespace models {

// The nearest victim (ties: lower index) that needs help and no other robot holds, at `site`
// (-1: anywhere); -1 if there is none.
int nearest_free_victim(MacroActionContext& c, int site = -1);

// Goes for `victim`: state().victim = victim and state().stage = `going`; picks it up at once
// (begin_pickup(picking)) when within the type's pick-up distance, else moves to within it
// (on_goal() on arrival).
void go_for_victim(MacroActionContext& c, int victim, int going, int picking);

// Stops and starts picking state().victim up: state().stage = `picking`, the victim claimed
// (state().claimed_victim; the others' on_victim_claimed), a pickup_start record, and
// on_timer(picking) after the type's pickup_duration.
void begin_pickup(MacroActionContext& c, int picking);

// Stops and starts the drop-off at the muster: a dropoff_start record and on_timer(tag) after
// the type's dropoff_duration.
void begin_dropoff(MacroActionContext& c, int tag);

// The stage numbers a pick-up kind gives its phases (state().stage values and wait tags).
struct PickUpStages {
  int going = 0;    // moving to within pick-up distance of state().victim
  int picking = 1;  // stationary, picking it up
  int idling = 2;   // found nobody: one primitive step of doing nothing, then the kind ends
};

// The start of a pick-up: goes for the nearest free victim at `site` (-1: anywhere), or, with
// none, stops and idles one primitive step (state().stage = idling, on_timer(idling) after
// it) so that the robot does not decide again at the same instant.
void start_pickup(MacroActionContext& c, int site, const PickUpStages& stages);

// The end of the pick-up wait (on_timer(picking)): state().victim is carried from now on (a
// pickup record). Returns it; the kind then ends or goes on, and tells the others
// (victim_gone) in its own order.
int complete_pickup(MacroActionContext& c);

}  // namespace models
