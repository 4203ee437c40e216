// Model catalog JSON: formats::ParseModelCatalog; what it accepts is written and read back
// exactly.
#include "core/formats/catalog_json.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hl;
  absl::StatusOr<formats::CatalogReadResult> read =
      formats::ParseModelCatalog(fuzz::AsText(data, size), "models.json");
  if (!read.ok()) return 0;
  const std::string written = formats::WriteModelCatalog(read->catalog);
  absl::StatusOr<formats::CatalogReadResult> again =
      formats::ParseModelCatalog(written, "written.json");
  fuzz::Check(again.ok() && again->errors.empty(), "a written catalog reads back");
  fuzz::Check(formats::WriteModelCatalog(again->catalog) == written, "the catalog round-trips");
  return 0;
}
