// The reference system's prior folder: formats::ParseReferencePriors on the files of one input.
// The input is files separated by lines "%%%"; each file's first line is its name in the folder
// ("104.json", "104-7.json", "hyper/104-7_9.json"), the rest its content.
#include <vector>

#include "core/formats/reference_priors.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hl;
  std::vector<formats::ReferencePriorFile> files;
  for (absl::string_view record : fuzz::SplitRecords(fuzz::AsText(data, size))) {
    const size_t eol = record.find('\n');
    formats::ReferencePriorFile& file = files.emplace_back();
    file.name = std::string(record.substr(0, eol));
    if (eol != absl::string_view::npos) file.text = std::string(record.substr(eol + 1));
  }
  (void)formats::ParseReferencePriors(files);
  return 0;
}
