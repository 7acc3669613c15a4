// Work in a child process: each way it can end comes back as its outcome, and this process goes
// on.

#include "twin/process/isolated_call.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "twin/core/error.h"

namespace props {
namespace {

// AddressSanitizer takes the child's segfault and its running out of memory for its own: it
// reports them and exits with status 1, so the child ends without a result and no signal.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kUnderAsan = true;
#else
constexpr bool kUnderAsan = false;
#endif

TEST(IsolatedCall, ResultComesBackByteForByte) {
  std::string bytes;
  for (int i = 0; i < 300000; ++i) bytes += static_cast<char>(i * 7);  // more than a pipe holds
  const IsolatedResult r = runIsolated([&] { return bytes; }, {});
  ASSERT_EQ(r.outcome, IsolatedOutcome::kOk);
  EXPECT_EQ(r.payload, bytes);
}

TEST(IsolatedCall, ThrownErrorIsItsMessage) {
  const IsolatedResult r =
      runIsolated([]() -> std::string { throw InputError("part.step: entity #16: bad"); }, {});
  EXPECT_EQ(r.outcome, IsolatedOutcome::kFailed);
  EXPECT_EQ(r.payload, "part.step: entity #16: bad");
}

TEST(IsolatedCall, CrashIsAnOutcomeNotTheEnd) {
  const IsolatedResult r = runIsolated(
      []() -> std::string {
        std::raise(SIGSEGV);
        return "never";
      },
      {});
  EXPECT_EQ(r.outcome, IsolatedOutcome::kCrashed);
  if (!kUnderAsan) {
    EXPECT_EQ(r.signal, SIGSEGV);
  }
  EXPECT_NE(describeSignal(SIGSEGV).find("SIGSEGV"), std::string::npos);
  const IsolatedResult a = runIsolated([]() -> std::string { std::abort(); }, {});
  EXPECT_EQ(a.outcome, IsolatedOutcome::kCrashed);
  EXPECT_EQ(a.signal, SIGABRT);
}

TEST(IsolatedCall, HangIsKilledAtTheTimeLimit) {
  const IsolatedResult r = runIsolated(
      []() -> std::string {
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
      },
      {0.3, 1024.0});
  EXPECT_EQ(r.outcome, IsolatedOutcome::kTimedOut);
}

TEST(IsolatedCall, RunawayMemoryStopsAtTheLimit) {
  const IsolatedResult r = runIsolated(
      []() -> std::string {
        std::vector<std::vector<char>> blocks;
        for (int i = 0; i < 64; ++i) blocks.emplace_back(std::size_t{64} << 20, 'x');  // 4 GiB
        return std::to_string(blocks.size());
      },
      {30.0, 256.0});
  EXPECT_EQ(r.outcome, kUnderAsan ? IsolatedOutcome::kCrashed : IsolatedOutcome::kOutOfMemory);
}

}  // namespace
}  // namespace props
