#pragma once
// gtest's view of a child's wait status (tt::test::ChildProcess::stop()/wait()): which code, which signal.

#include <optional>

#include <gtest/gtest.h>
#include <sys/wait.h>

namespace tt::test {

/// Success when the child exited with `code`; otherwise says how it ended (still running, signal, status).
inline ::testing::AssertionResult exited_with(std::optional<int> status, int code) {
  if (!status) return ::testing::AssertionFailure() << "still running at the deadline";
  if (WIFSIGNALED(*status)) return ::testing::AssertionFailure() << "killed by signal " << WTERMSIG(*status);
  if (!WIFEXITED(*status) || WEXITSTATUS(*status) != code)
    return ::testing::AssertionFailure() << "exit status " << WEXITSTATUS(*status) << ", expected " << code;
  return ::testing::AssertionSuccess();
}

}  // namespace tt::test
