// EventHub: live events to their subscribers, filtered by type, replayed after a Last-Event-ID,
// dropped oldest-first for a slow subscriber without blocking publishers; SSE frames.

#include "adit/server/event_hub.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <map>
#include <thread>
#include <vector>

namespace {

using adit::server::EventHub;
using adit::server::LiveEvent;
using namespace std::chrono_literals;

// Generous: only a broken hub waits this long.
constexpr auto kWait = 30s;

std::vector<std::uint64_t> drain(EventHub::Subscription& s) {
  std::vector<std::uint64_t> ids;
  while (auto e = s.next(0ms)) ids.push_back(e->id);
  return ids;
}

TEST(EventHub, NumbersEventsAndDeliversThemWithTheirData) {
  EventHub hub;
  const auto all = hub.subscribe();
  EXPECT_EQ(hub.publish("robot.lost", {{"robot_id", "r1"}}, 12.5), 1U);
  EXPECT_EQ(hub.publish("progress", {{"seq", 3}}, 13.0), 2U);
  EXPECT_EQ(hub.last_id(), 2U);
  const auto first = all->next(kWait);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->id, 1U);
  EXPECT_EQ(first->type, "robot.lost");
  EXPECT_EQ(first->data.at("robot_id"), "r1");
  EXPECT_DOUBLE_EQ(first->stamp_s, 12.5);
  const auto second = all->next(kWait);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->id, 2U);
  EXPECT_FALSE(all->next(0ms));
  EXPECT_FALSE(all->closed());
}

TEST(EventHub, ASubscriptionGetsOnlyItsTypes) {
  EventHub hub;
  const auto lost = hub.subscribe({"robot.lost", "mission.ended"});
  const auto all = hub.subscribe();
  hub.publish("progress", {}, 1);
  hub.publish("robot.lost", {}, 2);
  hub.publish("robot.state", {}, 3);
  hub.publish("mission.ended", {}, 4);
  EXPECT_EQ(drain(*lost), (std::vector<std::uint64_t>{2, 4}));
  EXPECT_EQ(drain(*all), (std::vector<std::uint64_t>{1, 2, 3, 4}));
}

TEST(EventHub, ABadTypeIsRefused) {
  EventHub hub;
  adit::test::expect_invalid([&] { hub.publish("", {}, 0); }, "event type '': accepted: ");
  adit::test::expect_invalid([&] { hub.publish("a\nb", {}, 0); }, "letters, digits");
  adit::test::expect_invalid([&] { (void)hub.subscribe({}, std::nullopt, 0); }, "queue_limit 0");
  EXPECT_EQ(hub.last_id(), 0U);
}

TEST(EventHub, ReplaysWhatFollowedTheLastEventIdThenTheLiveEvents) {
  EventHub hub(16);
  for (int i = 0; i < 6; ++i) hub.publish(i % 2 == 0 ? "progress" : "robot.lost", {}, i);
  const auto resumed = hub.subscribe({}, 3);
  const auto lost = hub.subscribe({"robot.lost"}, 1);
  const auto caught_up = hub.subscribe({}, 6);
  hub.publish("progress", {}, 7);
  EXPECT_EQ(drain(*resumed), (std::vector<std::uint64_t>{4, 5, 6, 7}));
  EXPECT_EQ(drain(*lost), (std::vector<std::uint64_t>{2, 4, 6}));
  EXPECT_EQ(drain(*caught_up), (std::vector<std::uint64_t>{7}));
  EXPECT_EQ(resumed->missed(), 0U);
  EXPECT_EQ(caught_up->missed(), 0U);
}

// An id older than the ring: what is kept is replayed and missed() counts what is not.
TEST(EventHub, AnIdOlderThanTheRingReplaysWhatIsKeptAndCountsTheRest) {
  EventHub hub(4);
  for (int i = 0; i < 10; ++i) hub.publish("progress", {}, i);  // the ring keeps 7..10
  const auto old = hub.subscribe({}, 2);
  EXPECT_EQ(drain(*old), (std::vector<std::uint64_t>{7, 8, 9, 10}));
  EXPECT_EQ(old->missed(), 4U);  // 3, 4, 5, 6
  // An id this hub never gave (an earlier run of the server): the whole ring, 1..6 missed.
  const auto earlier_run = hub.subscribe({}, 5000);
  EXPECT_EQ(drain(*earlier_run), (std::vector<std::uint64_t>{7, 8, 9, 10}));
  EXPECT_EQ(earlier_run->missed(), 6U);
  // Without a ring nothing is replayed.
  EventHub none(0);
  none.publish("progress", {}, 0);
  const auto s = none.subscribe({}, 0);
  EXPECT_TRUE(drain(*s).empty());
  EXPECT_EQ(s->missed(), 1U);
}

TEST(EventHub, ASlowSubscriberLosesItsOldestEventsCountedAndNobodyWaits) {
  EventHub hub;
  const auto slow = hub.subscribe({}, std::nullopt, 4);
  const auto fast = hub.subscribe();
  // The publisher is this thread and the slow subscriber never reads: publish returning at
  // all shows it does not wait for a full queue.
  for (int i = 0; i < 10; ++i) hub.publish("progress", {{"i", i}}, i);
  EXPECT_EQ(slow->dropped(), 6U);
  EXPECT_EQ(drain(*slow), (std::vector<std::uint64_t>{7, 8, 9, 10}));
  EXPECT_EQ(fast->dropped(), 0U);
  EXPECT_EQ(drain(*fast).size(), 10U);
  // A replay larger than the queue keeps its newest events too.
  const auto replayed = hub.subscribe({}, 0, 3);
  EXPECT_EQ(replayed->dropped(), 7U);
  EXPECT_EQ(drain(*replayed), (std::vector<std::uint64_t>{8, 9, 10}));
}

TEST(EventHub, ManyPublishersAndSubscribersSeeIdsStrictlyIncreasing) {
  constexpr int kPublishers = 4;
  constexpr int kEach = 2000;
  EventHub hub(64);
  const auto a = hub.subscribe({}, std::nullopt, kPublishers * kEach);
  const auto b = hub.subscribe({"progress"}, std::nullopt, kPublishers * kEach);
  struct Seen {
    std::vector<std::uint64_t> ids;
    std::map<int, std::vector<int>> seq;  // per publisher
  };
  const auto consume = [](EventHub::Subscription& s, std::size_t expected) {
    Seen seen;
    while (seen.ids.size() < expected) {
      const auto e = s.next(kWait);
      if (!e) break;  // a lost event: the size check below fails
      seen.ids.push_back(e->id);
      seen.seq[e->data.at("p").get<int>()].push_back(e->data.at("n").get<int>());
    }
    return seen;
  };
  auto seen_a = std::async(std::launch::async, consume, std::ref(*a), kPublishers * kEach);
  auto seen_b = std::async(std::launch::async, consume, std::ref(*b), kPublishers * kEach / 2);
  std::vector<std::thread> publishers;
  for (int p = 0; p < kPublishers; ++p) {
    publishers.emplace_back([&hub, p] {
      for (int n = 0; n < kEach; ++n) {
        hub.publish(n % 2 == 0 ? "progress" : "robot.state", {{"p", p}, {"n", n}}, n);
      }
    });
  }
  for (auto& t : publishers) t.join();
  for (auto* f : {&seen_a, &seen_b}) {
    const Seen seen = f->get();
    const std::size_t expected = f == &seen_a ? kPublishers * kEach : kPublishers * kEach / 2;
    ASSERT_EQ(seen.ids.size(), expected);
    for (std::size_t i = 1; i < seen.ids.size(); ++i) ASSERT_LT(seen.ids[i - 1], seen.ids[i]);
    for (const auto& [p, ns] : seen.seq) {
      for (std::size_t i = 1; i < ns.size(); ++i) ASSERT_LT(ns[i - 1], ns[i]) << "publisher " << p;
    }
  }
  EXPECT_EQ(a->dropped(), 0U);
  EXPECT_EQ(hub.last_id(), static_cast<std::uint64_t>(kPublishers * kEach));
}

TEST(EventHub, CloseWakesEveryWaiterAndLaterSubscriptionsAreClosed) {
  EventHub hub;
  const auto one = hub.subscribe();
  const auto two = hub.subscribe({"robot.lost"});
  std::promise<void> waiting;
  std::atomic<int> started{0};
  const auto wait = [&](EventHub::Subscription& s) {
    if (++started == 2) waiting.set_value();
    return s.next(std::chrono::hours(24));  // only close() ends this
  };
  auto r1 = std::async(std::launch::async, wait, std::ref(*one));
  auto r2 = std::async(std::launch::async, wait, std::ref(*two));
  waiting.get_future().wait();
  hub.close();
  ASSERT_EQ(r1.wait_for(kWait), std::future_status::ready);
  ASSERT_EQ(r2.wait_for(kWait), std::future_status::ready);
  EXPECT_FALSE(r1.get());
  EXPECT_FALSE(r2.get());
  EXPECT_TRUE(one->closed());
  EXPECT_EQ(hub.subscribers(), 0U);
  const auto late = hub.subscribe();
  EXPECT_TRUE(late->closed());
  EXPECT_FALSE(late->next(kWait));                // at once: closed
  EXPECT_EQ(hub.publish("progress", {}, 1), 1U);  // still numbered and kept, sent to no one
}

TEST(EventHub, ASubscriptionUnsubscribesOnCloseAndDestructionAndMayOutliveItsHub) {
  auto hub = std::make_unique<EventHub>();
  auto kept = hub->subscribe();
  {
    const auto gone = hub->subscribe();
    EXPECT_EQ(hub->subscribers(), 2U);
  }
  EXPECT_EQ(hub->subscribers(), 1U);
  std::promise<void> waiting;
  auto woken = std::async(std::launch::async, [&] {
    waiting.set_value();
    return kept->next(std::chrono::hours(24));
  });
  waiting.get_future().wait();
  kept->close();
  ASSERT_EQ(woken.wait_for(kWait), std::future_status::ready);
  EXPECT_FALSE(woken.get());
  EXPECT_EQ(hub->subscribers(), 0U);
  hub->publish("progress", {}, 0);
  EXPECT_FALSE(kept->next(0ms));
  auto orphan = hub->subscribe();
  hub.reset();
  EXPECT_TRUE(orphan->closed());
  orphan.reset();  // no hub to leave: nothing happens
}

TEST(EventHub, SseFramesFollowTheSpec) {
  LiveEvent e{42, "task.finished", {{"task_id", 7}, {"reason", "line one\nline two"}}, 3.5};
  EXPECT_EQ(adit::server::sse_frame(e),
            "id: 42\nevent: task.finished\ndata: "
            "{\"reason\":\"line one\\nline two\",\"task_id\":7}\n\n");
  e.data = {{"name", std::string("bad \xff byte")}};
  EXPECT_EQ(adit::server::sse_frame(e),
            "id: 42\nevent: task.finished\ndata: {\"name\":\"bad \xEF\xBF\xBD byte\"}\n\n");
  EXPECT_EQ(adit::server::sse_comment("keep-alive"), ": keep-alive\n\n");
  EXPECT_EQ(adit::server::sse_comment("two\nlines"), ": two lines\n\n");
}

}  // namespace
