// Conversion between core records and the generated IDL types (idl/wire/src/convert.hpp),
// through the CDR bytes the DDS writers send: the new dropped-view fields of progress and
// results, and the samples no valid record produces.

#include "adit_msgPubSubTypes.h"
#include "convert.hpp"
#include "wire_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace adit::wire {
namespace {

// `m` serialised to CDR by its generated type support and read back.
template <class PubSubType, class Msg>
Msg through_cdr(Msg m) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  Msg back;
  EXPECT_TRUE(type.deserialize(&payload, &back));
  return back;
}

// Expects from_idl(m) to throw std::invalid_argument whose message holds `needle`.
void expect_rejected(const msg::TaskResult& m, const std::string& needle) {
  try {
    (void)internal::from_idl(m);
    ADD_FAILURE() << "accepted; expected an error naming " << needle;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Convert, ResultWithDroppedViewsSurvivesCdrIntact) {
  const core::TaskResult sent = test::sample_result("r1");
  const core::TaskResult got =
      internal::from_idl(through_cdr<msg::TaskResultPubSubType>(internal::to_idl(sent)));
  EXPECT_EQ(got.status, sent.status);
  EXPECT_EQ(got.reason, sent.reason);
  EXPECT_EQ(got.views_visited, 10U);
  EXPECT_EQ(got.views_dropped, 4U);
  ASSERT_EQ(got.dropped.size(), 4U);
  for (std::size_t i = 0; i < got.dropped.size(); ++i) {
    EXPECT_EQ(got.dropped[i].plan_index, sent.dropped[i].plan_index) << i;
    EXPECT_EQ(got.dropped[i].reason, sent.dropped[i].reason) << i;
    EXPECT_EQ(got.dropped[i].detail, sent.dropped[i].detail) << i;
  }
  EXPECT_EQ(got.dropped[3].detail.size(), 256U) << "a detail at the bound is kept whole";
}

TEST(Convert, ResultWithoutDropsAndProgressCountSurviveCdr) {
  core::TaskResult none = test::sample_result("r1");
  none.dropped.clear();
  none.views_dropped = 0;
  const core::TaskResult got =
      internal::from_idl(through_cdr<msg::TaskResultPubSubType>(internal::to_idl(none)));
  EXPECT_EQ(got.views_dropped, 0U);
  EXPECT_TRUE(got.dropped.empty());

  core::ProgressSample p = test::sample_progress("r1", 4);
  p.views_dropped = 11;
  const core::ProgressSample back =
      internal::from_idl(through_cdr<msg::ProgressPubSubType>(internal::to_idl(p)));
  EXPECT_EQ(back.views_dropped, 11U);
  EXPECT_EQ(back.views_visited, 7U);
  EXPECT_EQ(back.seq, 4U);
}

TEST(Convert, InspectionQualityFiguresSurviveCdrAndNaNMeansNotMeasured) {
  core::TaskResult r = test::sample_result("r1");
  r.coverage_at_spec = 0.93;
  r.mean_gsd_mm = 17.4;
  r.max_gsd_mm = 19.0;
  r.settle_time_s = 3.6;
  r.steady_rms_error = 0.019;
  const core::TaskResult got =
      internal::from_idl(through_cdr<msg::TaskResultPubSubType>(internal::to_idl(r)));
  EXPECT_EQ(got.coverage_at_spec, 0.93);
  EXPECT_EQ(got.mean_gsd_mm, 17.4);
  EXPECT_EQ(got.max_gsd_mm, 19.0);
  EXPECT_EQ(got.settle_time_s, 3.6);
  EXPECT_EQ(got.steady_rms_error, 0.019);
  r.settle_time_s = std::numeric_limits<double>::quiet_NaN();  // never settled
  EXPECT_TRUE(
      std::isnan(internal::from_idl(through_cdr<msg::TaskResultPubSubType>(internal::to_idl(r)))
                     .settle_time_s));
  msg::TaskResult bad = internal::to_idl(test::sample_result("r1"));
  bad.coverage_at_spec(1.5);
  expect_rejected(bad, "TaskResult.coverage_at_spec must be in [0, 1] or NaN");

  core::ProgressSample p = test::sample_progress("r1", 4);
  p.taking_view = true;
  p.coverage = 0.5;
  p.gsd_mm = 18.2;
  const core::ProgressSample back =
      internal::from_idl(through_cdr<msg::ProgressPubSubType>(internal::to_idl(p)));
  EXPECT_TRUE(back.taking_view);
  EXPECT_EQ(back.coverage, 0.5);
  EXPECT_EQ(back.gsd_mm, 18.2);
}

TEST(Convert, UnknownDropReasonIsRejectedNamingTheEntry) {
  msg::TaskResult m = internal::to_idl(test::sample_result("r1"));
  m.dropped()[1].reason(static_cast<msg::DropReason>(7));
  expect_rejected(m, "TaskResult.dropped[1].reason: unknown value 7");
  m.dropped()[1].reason(msg::DROP_OTHER);
  EXPECT_EQ(internal::from_idl(m).dropped[1].reason, core::DropReason::kOther);
}

TEST(Convert, MoreDroppedViewsThanTheBoundOrAMiscountAreRejected) {
  msg::TaskResult m = internal::to_idl(test::sample_result("r1"));
  m.dropped().resize(4097);
  m.views_dropped(4097);
  expect_rejected(m, "TaskResult.dropped has 4097 entries; at most 4096");
  msg::TaskResult miscounted = internal::to_idl(test::sample_result("r1"));
  miscounted.views_dropped(5);
  expect_rejected(miscounted, "TaskResult.views_dropped is 5; it must equal the 4 entries");
}

TEST(Convert, DropReasonsMatchTheIdlEnumeratorsOneToOne) {
  EXPECT_EQ(static_cast<int>(msg::DROP_IN_COLLISION),
            static_cast<int>(core::DropReason::kInCollision));
  EXPECT_EQ(static_cast<int>(msg::DROP_UNREACHABLE),
            static_cast<int>(core::DropReason::kUnreachable));
  EXPECT_EQ(static_cast<int>(msg::DROP_NO_PROGRESS),
            static_cast<int>(core::DropReason::kNoProgress));
  EXPECT_EQ(static_cast<int>(msg::DROP_OTHER), static_cast<int>(core::DropReason::kOther));
  EXPECT_EQ(core::to_string(core::DropReason::kInCollision), "in_collision");
  EXPECT_EQ(core::to_string(core::DropReason::kUnreachable), "unreachable");
  EXPECT_EQ(core::to_string(core::DropReason::kNoProgress), "no_progress");
  EXPECT_EQ(core::to_string(core::DropReason::kOther), "other");
}

}  // namespace
}  // namespace adit::wire
