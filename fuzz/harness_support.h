// What the harnesses share: how an input that breaks a rule is reported. An abort is what
// libFuzzer records as a crash (with the input saved), and what fails the corpus replay.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace aeroblocks::fuzz {

// AEROBLOCKS_FUZZ_VERBOSE=1: the harnesses print what each input came to (a refusal's message,
// the server's log), to check by hand that the seeds reach as far as they should.
inline bool verbose() {
  static const bool on = [] {
    const char* v = std::getenv("AEROBLOCKS_FUZZ_VERBOSE");
    return v && *v && *v != '0';
  }();
  return on;
}

[[noreturn]] inline void reject(const char* harness, const char* rule, const char* detail) {
  std::fprintf(stderr, "%s: %s: %s\n", harness, rule, detail);
  std::abort();
}

}  // namespace aeroblocks::fuzz
