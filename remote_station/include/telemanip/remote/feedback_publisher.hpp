#pragma once
// What the remote tells the operator every Delta_r3 (and at once on a fresh command with
// --feedback on-command): gamma^r, B with its cause and refused direction in the flags, the
// grasp state, the contact figures of the newest decision, the scheme's port value, and the
// echo of the newest command (its sequence, its send time and how long it waited here) from
// which the local station measures the round trip without synchronised clocks. Pure: no link.
#include <cstdint>

#include "telemanip/protocol/message_receiver.hpp"
#include "telemanip/protocol/messages.hpp"
#include "telemanip/remote/checker.hpp"

namespace telemanip::remote {

struct RemoteStatus;

// The flags word: the watchdog, no command yet, the refused direction and B's cause (a latched
// hand fault is B with cause hand_fault); the safe-stop bit is kept from the previous word.
std::uint16_t feedback_flags(const RemoteStatus& status, bool command_timed_out, bool have_command);

protocol::FeedbackMsg make_feedback(const RemoteStatus& status, const CheckerDiagnostics& newest_decision,
                                    double alpha_rad, double port_value,
                                    const protocol::MessageReceiver<protocol::CommandMsg>& commands,
                                    std::int64_t now_ns);

}  // namespace telemanip::remote
