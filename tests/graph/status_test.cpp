// Status and Result basics (no model files needed).
#include <gtest/gtest.h>

#include <memory>

#include "trajrt/status.h"

namespace trajrt {
namespace {

TEST(StatusTest, OkAndErrors) {
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_EQ(Status::Ok().to_string(), "ok");
  const Status s = Status::CorruptModel("tensor 'w' is short");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::corrupt_model);
  EXPECT_EQ(s.to_string(), "corrupt_model: tensor 'w' is short");
  EXPECT_EQ(s.with_context("a.trajrt").message(), "a.trajrt: tensor 'w' is short");
  EXPECT_TRUE(Status::Ok().with_context("x").ok());
}

TEST(StatusTest, ResultHoldsMoveOnlyValue) {
  Result<std::unique_ptr<int>> r(std::make_unique<int>(7));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(**r, 7);
  std::unique_ptr<int> v = std::move(r).value();
  EXPECT_EQ(*v, 7);
}

TEST(StatusTest, ResultHoldsError) {
  Result<int> r(Status::NotFound("no agent 'CYCLIST'"));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::not_found);
}

Status fails_then_propagates() {
  TRAJRT_RETURN_IF_ERROR(Status::Unsupported("version 9"));
  return Status::Internal("not reached");
}

TEST(StatusTest, ReturnIfError) { EXPECT_EQ(fails_then_propagates().code(), StatusCode::unsupported); }

}  // namespace
}  // namespace trajrt
