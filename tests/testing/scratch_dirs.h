// Scratch folders for tests that write files (clusters, journals, command runs): made fresh under
// the test temporary folder, and removed when the test that made them passes. A failed test's
// folders are kept, and named on stderr, for a look at what its processes wrote.
#pragma once

#include <string>

namespace hl::testing {

// `<TempDir>/<name>_<pid>`, emptied and created. Owned by the running test: removed at its end if
// it passed. One made outside a test (in SetUpTestSuite) is the suite's, removed at the suite's
// end if every test of it passed; one made outside any suite lasts until the program ends.
std::string ScratchDir(const std::string& name);

}  // namespace hl::testing
