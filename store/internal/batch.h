// Checks shared by the store implementations before anything is written.
#pragma once

#include "absl/status/status.h"
#include "store/prior_store.h"

namespace hl::store::internal {

// InvalidArgument naming the entry and field for an empty or NUL-containing id, a non-finite
// number, or a hyper-prior whose length differs from its key's.
absl::Status ValidateBatch(const WriteBatch& batch);

}  // namespace hl::store::internal
