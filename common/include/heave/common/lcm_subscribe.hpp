// heave::lcm_subscribe<&Class::method>(lcm, channel, object): LCM's member-handler subscribe()
// without its (handler->*method)(...) expression, which GCC 12 miscompiles under
// -fsanitize=vptr (a load from address 0 on every message; docs/hardening.md). It subscribes a
// plain function through LCM's subscribeFunction(), and that function calls the method, whose
// address is a compile-time constant here. Same handler signatures as lcm::LCM::subscribe:
//   void C::m(const lcm::ReceiveBuffer*, const std::string& channel)                  raw bytes
//   void C::m(const lcm::ReceiveBuffer*, const std::string& channel, const Msg* msg)  decoded
#pragma once

#include <string>

#include <lcm/lcm-cpp.hpp>

namespace heave {
namespace detail {

template <auto Method>
struct LcmMemberHandler;

template <class C, void (C::*Method)(const lcm::ReceiveBuffer*, const std::string&)>
struct LcmMemberHandler<Method> {
  using Class = C;
  static void call(const lcm::ReceiveBuffer* rbuf, const std::string& channel, C* self) {
    (self->*Method)(rbuf, channel);
  }
  static lcm::Subscription* subscribe(lcm::LCM& lcm, const std::string& channel, C* self) {
    return lcm.subscribeFunction(channel, &call, self);
  }
};

template <class C, class Msg, void (C::*Method)(const lcm::ReceiveBuffer*, const std::string&, const Msg*)>
struct LcmMemberHandler<Method> {
  using Class = C;
  static void call(const lcm::ReceiveBuffer* rbuf, const std::string& channel, const Msg* msg, C* self) {
    (self->*Method)(rbuf, channel, msg);
  }
  static lcm::Subscription* subscribe(lcm::LCM& lcm, const std::string& channel, C* self) {
    return lcm.subscribeFunction(channel, &call, self);
  }
};

}  // namespace detail

template <auto Method>
lcm::Subscription* lcm_subscribe(lcm::LCM& lcm, const std::string& channel,
                                 typename detail::LcmMemberHandler<Method>::Class* self) {
  return detail::LcmMemberHandler<Method>::subscribe(lcm, channel, self);
}

}  // namespace heave
