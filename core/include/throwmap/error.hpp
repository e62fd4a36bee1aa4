// Caller-input errors (the middle of the three error tiers): thrown by core for bad
// input, mapped to a 4xx by the server and to a message + exit code by the CLI.
// Broken invariants abort (TM_ASSERT); expected outcomes are status values in results.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace throwmap {

// Bad input: a file, a model element or a request field that breaks a rule.
class InputError : public std::runtime_error {
 public:
  // `field` names the offending element (e.g. "joint 'RSP' origin", "samples").
  InputError(std::string field, const std::string& rule)
      : std::runtime_error(field.empty() ? rule : field + ": " + rule), field_(std::move(field)), rule_(rule) {}
  const std::string& field() const { return field_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string field_;
  std::string rule_;
};

[[noreturn]] inline void invariant_failed(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "throwmap: invariant broken: %s at %s:%d\n", expr, file, line);
  std::abort();
}

}  // namespace throwmap

#define TM_ASSERT(expr) ((expr) ? static_cast<void>(0) : ::throwmap::invariant_failed(#expr, __FILE__, __LINE__))
