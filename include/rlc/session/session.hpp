// The therapy session component: TherapySession (the supervised, paced, logged
// loop that drives the robot), its settings (SessionConfig), its state
// machine, states and commands, the deadline monitor and cycle metrics, the
// log, the mailbox and the status snapshot. Needs threads (link
// rlc::session). A session from a scenario: scenario/session.hpp.
#pragma once

#include "rlc/session/cycle_metrics.hpp"
#include "rlc/session/deadline_monitor.hpp"
#include "rlc/session/seqlock.hpp"
#include "rlc/session/session_config.hpp"
#include "rlc/session/session_log.hpp"
#include "rlc/session/session_state.hpp"
#include "rlc/session/spsc_ring.hpp"
#include "rlc/session/state_machine.hpp"
#include "rlc/session/therapy_session.hpp"
