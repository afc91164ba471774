#pragma once
/// @file
/// The receiving side of the lockstep protocol: what one observation message of a simulator
/// is to the node that answers it (ppos_trainer through training::StreamDriver, ppos_policy).
/// ROS-free, so that the protocol is tested without a roscore; the nodes pass in the fields of
/// each message and the caller id of its publisher.
///
/// The protocol: a simulator process has a random session id; its observations carry the
/// session and a step index, and the first one of a session (or after its reset service)
/// has is_reset set. An unanswered observation is published again (same session and step).
/// An answering node must
/// - take observations only from the simulator it is paired with (anyone can publish on a
///   ROS topic: forged steps would put fake episodes into the training);
/// - answer each step once, and again only when that answer was lost: a copy of the step
///   answered last that arrives after the answer went out (resend_wanted()). Copies that the
///   simulator published before the answer reached it (during a long step, say) are late: it
///   has moved on, and would refuse a second answer as stale;
/// - learn from rewards only across consecutive steps of one session: a new session, a reset
///   or a gap in the steps (messages lost) starts the stream again and cuts the episodes in
///   progress, so that no episode mixes two streams.

#include <atomic>
#include <cstdint>
#include <string>
#include <utility>

namespace ppos::training {

/// What an observation message is to the answering node.
enum class StreamMessage {
  kForeign,     ///< from another publisher than the paired simulator: refuse it (counted)
  kAnswered,    ///< a step of the current session already answered (republished): ignore it
  kFirst,       ///< the first message (or the first after lose()): the stream starts here
  kNewSession,  ///< another session: the simulator restarted
  kReset,       ///< is_reset within the current session: the simulator was reset
  kGap,         ///< a later step than the next one: steps were missed
  kNext,        ///< the next step of the current session: its rewards follow the last answer
};

/// True for the messages that (re)start the stream: their rewards do not follow the last
/// answered step, and the episodes in progress end there, unreported.
inline bool starts_stream(StreamMessage m) {
  return m == StreamMessage::kFirst || m == StreamMessage::kNewSession ||
         m == StreamMessage::kReset || m == StreamMessage::kGap;
}

/// The state of one answered stream: the paired publisher, the session and the last step
/// answered. classify(), answered() and lose() are called from one thread at a time (the
/// subscription's callback, or under its owner's lock); accepts() and refused_foreign() from
/// any thread.
class LockstepStream {
 public:
  /// Accepts messages from the caller id `publisher` (a node name, e.g. "/ppos_sim"; in a
  /// nodelet manager, the manager's); empty: from any publisher.
  explicit LockstepStream(std::string publisher = {}) : publisher_(std::move(publisher)) {}

  /// Pairs the stream with `publisher` from the next message on (empty: any publisher).
  void set_publisher(std::string publisher) { publisher_ = std::move(publisher); }
  const std::string& publisher() const { return publisher_; }

  /// Whether a message of `publisher` is the paired publisher's; counts the refused ones. Reads
  /// only the pairing, which set_publisher() sets before any message: callable from any thread.
  bool accepts(const std::string& publisher) {
    if (publisher_.empty() || publisher == publisher_) return true;
    refused_foreign_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// What the message of `publisher` with `session`, `step` and `is_reset` is. Counts a
  /// foreign message and changes nothing else: call answered() once the message is acted on.
  StreamMessage classify(const std::string& publisher, std::uint64_t session, std::uint64_t step,
                         bool is_reset) {
    if (!accepts(publisher)) return StreamMessage::kForeign;
    if (!in_session_) return StreamMessage::kFirst;
    if (session != session_) return StreamMessage::kNewSession;
    if (step <= last_step_) return StreamMessage::kAnswered;
    if (is_reset) return StreamMessage::kReset;
    if (step != last_step_ + 1) return StreamMessage::kGap;
    return StreamMessage::kNext;
  }

  /// Records that step `step` of `session` has been answered, the answer sent at steady time
  /// `sent_ns` (any clock of the caller's, the same for resend_wanted()): the stream goes on
  /// from there.
  void answered(std::uint64_t session, std::uint64_t step, std::int64_t sent_ns = 0) {
    session_ = session;
    last_step_ = step;
    sent_ns_ = sent_ns;
    in_session_ = true;
  }

  /// Whether a message of `session` and `step` that classify() called kAnswered, received at
  /// `received_ns`, asks for the last answer again: it repeats the step answered last and came
  /// after the answer went out (the simulator republishes the step it waits on, so that answer
  /// was lost). Older steps, and copies received before the answer was sent, are late copies.
  bool resend_wanted(std::uint64_t session, std::uint64_t step, std::int64_t received_ns) const {
    return in_session_ && session == session_ && step == last_step_ && received_ns > sent_ns_;
  }

  /// Forgets the session (the answer failed): the next message starts the stream again.
  void lose() { in_session_ = false; }

  bool in_session() const { return in_session_; }
  std::uint64_t session() const { return session_; }
  /// The last step answered (meaningful when in_session()).
  std::uint64_t last_step() const { return last_step_; }
  /// Messages refused as foreign so far.
  std::uint64_t refused_foreign() const { return refused_foreign_.load(std::memory_order_relaxed); }

 private:
  std::string publisher_;
  bool in_session_ = false;
  std::uint64_t session_ = 0;
  std::uint64_t last_step_ = 0;
  std::int64_t sent_ns_ = 0;
  std::atomic<std::uint64_t> refused_foreign_{0};
};

}  // namespace ppos::training
