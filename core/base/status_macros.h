// Status propagation macros. Abseil 20220623 ships none, so they are written here, once.
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define HL_INTERNAL_CONCAT_IMPL(a, b) a##b
#define HL_INTERNAL_CONCAT(a, b) HL_INTERNAL_CONCAT_IMPL(a, b)

// Returns from the enclosing function when `expr` (an absl::Status) is not OK.
#define HL_RETURN_IF_ERROR(expr)             \
  do {                                       \
    ::absl::Status hl_status_ = (expr);      \
    if (!hl_status_.ok()) return hl_status_; \
  } while (false)

// `HL_ASSIGN_OR_RETURN(auto x, FunctionReturningStatusOr());`
#define HL_ASSIGN_OR_RETURN(lhs, expr) \
  HL_INTERNAL_ASSIGN_OR_RETURN(HL_INTERNAL_CONCAT(hl_statusor_, __LINE__), lhs, expr)
#define HL_INTERNAL_ASSIGN_OR_RETURN(tmp, lhs, expr) \
  auto tmp = (expr);                                 \
  if (!tmp.ok()) return std::move(tmp).status();     \
  lhs = std::move(tmp).value()
