#pragma once
// --record's view of a link: every data message sent and every data datagram received (with
// its verdict: accepted, or the reason it was refused) pushed into the station's EventQueue
// on the loop's thread, and the channels that turn them into JSON ("/<station>/command_sent",
// "/<station>/feedback_received", ...). Both stations use it with their own message types.
#include <cstdint>
#include <string>
#include <vector>

#include "telemanip/common/event_channel.hpp"
#include "telemanip/protocol/link.hpp"
#include "telemanip/protocol/message_fields.hpp"

namespace telemanip::protocol {

template <typename Msg>
struct DatagramSent {
  std::int64_t t_ns = 0;  // send time, the sender's clock [ns]
  Msg msg{};
};

template <typename Msg>
struct DatagramReceived {
  std::int64_t t_ns = 0;  // arrival, the receiver's clock [ns]
  DecodeStatus status = DecodeStatus::kOk;
  std::uint32_t bytes = 0;
  bool handshake = false;  // a HELLO, WELCOME, RETRY or COOKIE (its verdict is the handshake's)
  Msg msg{};               // a data message, when accepted
};

template <typename Msg>
void visit_fields(DatagramSent<Msg>& e, auto& v) {
  v.integer("t_ns", e.t_ns, "send time, the sender's clock [ns]");
  visit_fields(e.msg, v);
}

template <typename Msg>
void visit_fields(DatagramReceived<Msg>& e, auto& v) {
  v.integer("t_ns", e.t_ns, "arrival time, the receiver's clock [ns]");
  v.boolean("handshake", e.handshake, "a handshake message (HELLO, WELCOME, RETRY, COOKIE), not data");
  v.boolean("accepted", e.status == DecodeStatus::kOk, "the datagram was accepted");
  v.text("verdict", to_string(e.status), "ok, or why it was refused (docs/PROTOCOL.md section 6)");
  v.integer("bytes", e.bytes, "datagram size [B]");
  if (v.mode() == JsonFields::Mode::kSchema || (e.status == DecodeStatus::kOk && !e.handshake)) {
    v.begin("message", "the message, when accepted");
    visit_fields(e.msg, v);
    v.end();
  }
}

template <typename TxMsg, typename RxMsg>
class LinkRecorder final : public LinkObserver<TxMsg, RxMsg> {
 public:
  LinkRecorder(EventQueue& queue, std::uint16_t sent_kind, std::uint16_t received_kind)
      : queue_(queue), sent_kind_(sent_kind), received_kind_(received_kind) {}
  void sent(const TxMsg& msg, std::int64_t send_ns) override {
    queue_.push(sent_kind_, DatagramSent<TxMsg>{send_ns, msg});
  }
  void received(DecodeStatus status, const RxMsg* accepted, std::int64_t receive_ns, std::size_t bytes,
                bool handshake) override {
    DatagramReceived<RxMsg> e;
    e.t_ns = receive_ns;
    e.status = status;
    e.bytes = static_cast<std::uint32_t>(bytes);
    e.handshake = handshake;
    if (accepted != nullptr) e.msg = *accepted;
    queue_.push(received_kind_, e);
  }

  // The two channels: topic_prefix + "_sent" and + "_received".
  static std::vector<EventChannel> channels(std::uint16_t sent_kind, std::uint16_t received_kind,
                                            const std::string& sent_topic, const std::string& received_topic) {
    return {{sent_kind, sent_topic, "telemanip" + dotted(sent_topic),
             [](std::span<const std::uint8_t> b, JsonFields& f) {
               auto e = event_record<DatagramSent<TxMsg>>(b);
               visit_fields(e, f);
               return true;
             }},
            {received_kind, received_topic, "telemanip" + dotted(received_topic),
             [](std::span<const std::uint8_t> b, JsonFields& f) {
               auto e = event_record<DatagramReceived<RxMsg>>(b);
               visit_fields(e, f);
               return true;
             }}};
  }

 private:
  static std::string dotted(std::string topic) {
    for (auto& c : topic)
      if (c == '/') c = '.';
    return topic;
  }
  EventQueue& queue_;
  std::uint16_t sent_kind_, received_kind_;
};

}  // namespace telemanip::protocol
