// LinkWatch (link_watch.hpp): the host notices another sender driving its run on an unsigned rig.
#include "heave/session/link_watch.hpp"

#include <gtest/gtest.h>

namespace heave::session {
namespace {

using S = heave::status_t;

heave::status_t status(std::int8_t state, std::int64_t run_id, std::int64_t policy_seq, std::int64_t pending_seq) {
  heave::status_t s{};
  s.state = state, s.run_id = run_id, s.policy_seq = policy_seq, s.pending_seq = pending_seq, s.rejected_seq = -1;
  return s;
}

heave::trial_t trial(std::int64_t run_id, std::int64_t policy_seq) {
  heave::trial_t t{};
  t.run_id = run_id, t.policy_seq = policy_seq;
  return t;
}

TEST(LinkWatch, ItsOwnPoliciesAndAnotherRunsReportsRaiseNothing) {
  LinkWatch w;
  EXPECT_FALSE(w.on_status(status(S::RUNNING, 5, 900, 901))) << "nothing sent yet (a resume's first status)";
  w.sent_policy(5, 10);
  w.sent_policy(5, 11);
  EXPECT_FALSE(w.on_status(status(S::RUNNING, 5, 10, 11)));
  EXPECT_FALSE(w.on_trial(trial(5, 11)));
  EXPECT_FALSE(w.on_trial(trial(5, 3))) << "a predecessor's seq (resume) is below ours";
  EXPECT_FALSE(w.on_status(status(S::RUNNING, 4, 5000, 5001))) << "another run (before our CENTER)";
  EXPECT_FALSE(w.on_trial(trial(4, 5000)));
  // Outside RUNNING the rig may still hold an older run's table after our CENTER.
  EXPECT_FALSE(w.on_status(status(S::READY, 5, 5000, 5001)));
  EXPECT_FALSE(w.alarmed());
}

TEST(LinkWatch, ASeqThisHostNeverSentIsAnAlarmNamingItAndSigningOnce) {
  LinkWatch w;
  w.sent_policy(5, 1);
  w.sent_policy(5, 2);
  const auto a = w.on_status(status(S::RUNNING, 5, 2, 1000002));
  ASSERT_TRUE(a);
  EXPECT_NE(a->find("pending policy seq 1000002 of run 5, which this host never sent"), std::string::npos) << *a;
  EXPECT_NE(a->find("(the last this host sent is 2)"), std::string::npos) << *a;
  EXPECT_NE(a->find("Signing prevents this"), std::string::npos) << *a;
  EXPECT_TRUE(w.alarmed());
  EXPECT_FALSE(w.on_trial(trial(5, 1000002))) << "said once";

  LinkWatch t;
  t.sent_policy(5, 7);
  const auto b = t.on_trial(trial(5, 8));
  ASSERT_TRUE(b);
  EXPECT_NE(b->find("trial of policy seq 8 of run 5"), std::string::npos) << *b;

  LinkWatch r;
  r.sent_policy(5, 7);
  ASSERT_TRUE(r.on_status(status(S::RUNNING, 5, 9, -1)));
}

TEST(LinkWatch, ItsOwnPolicyRefusedAsStaleIsAnAlarmAndOtherRejectionsAreNot) {
  LinkWatch w;
  w.sent_policy(5, 3);
  w.sent_policy(5, 4);
  heave::status_t s = status(S::RUNNING, 5, 3, -1);
  s.rejected_seq = 4;
  s.rejection = "policy seq 4 rejected: peak |z| 0.07 m exceeds the limit 0.055 m";
  EXPECT_FALSE(w.on_status(s)) << "a limit is the rig's last word, not a takeover";
  s.rejected_seq = 2;  // not ours in this process
  s.rejection = "policy seq 2 rejected: seq 2 is stale or a duplicate: the last accepted seq is 1000000";
  EXPECT_FALSE(w.on_status(s));
  s.rejected_seq = 4;
  s.rejection = "policy seq 4 rejected: seq 4 is stale or a duplicate: the last accepted seq is 1000000";
  const auto a = w.on_status(s);
  ASSERT_TRUE(a);
  EXPECT_NE(a->find("refuses this host's own policy seq 4 as stale"), std::string::npos) << *a;
}

TEST(LinkWatch, ANewRunStartsAFreshRange) {
  LinkWatch w;
  w.sent_policy(5, 100);
  w.sent_policy(6, 1);  // a new run_id restarts the seqs
  EXPECT_TRUE(w.on_trial(trial(6, 2)));
}

}  // namespace
}  // namespace heave::session
