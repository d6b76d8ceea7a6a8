// Consumer of rlc::session: the session's lock-free parts and its settings,
// built against the installed package (threads come with the component).
#include <rlc/session/session.hpp>

#include <thread>

int main() {
  rlc::SpscRing<rlc::OperatorCommand> mailbox(8);
  std::thread producer([&] { (void)mailbox.try_push({rlc::OperatorCommandKind::kStart, 0, 7}); });
  producer.join();
  rlc::OperatorCommand got;
  rlc::SessionConfig config;
  config.validate();
  return mailbox.try_pop(got) && got.id == 7 ? 0 : 1;
}
