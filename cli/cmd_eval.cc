// `hyperlayout eval`: the quality metrics of design 7 for the layouts `hyperlayout layout` wrote.
#include <CLI/CLI.hpp>
#include <string>

#include "absl/strings/str_format.h"
#include "cli/command.h"
#include "core/eval/eval_files.h"
#include "core/formats/catalog_json.h"

namespace hl::cli {
namespace {

struct EvalFlags {
  std::string in;
  std::string out;
  std::string models;
  bool json = false;
};

int RunEval(const EvalFlags& flags) {
  std::optional<formats::CatalogReadResult> catalog;
  if (!flags.models.empty()) {
    absl::StatusOr<formats::CatalogReadResult> read = formats::ReadModelCatalog(flags.models);
    if (!read.ok()) {
      absl::FPrintF(stderr, "eval: %s\n", read.status().ToString());
      return 1;
    }
    catalog = *std::move(read);
  }
  absl::StatusOr<eval::EvalReport> report =
      eval::EvaluateFiles(flags.in, flags.out, catalog ? &catalog->catalog : nullptr);
  if (!report.ok()) {
    absl::FPrintF(stderr, "eval: %s\n", report.status().ToString());
    return 1;
  }
  absl::PrintF("%s", flags.json ? eval::ReportJson(*report) + "\n" : eval::ReportText(*report));
  if (report->objects_without_box > 0 || report->objects_without_category > 0) {
    // The figures are still computed, from what the files hold: say what they rest on.
    absl::FPrintF(stderr,
                  "eval: note: %d input objects carry no bbox (sized from the layout output) and "
                  "%d no coarseSemantic (tier from height: above 5 cm stands on a surface)%s; "
                  "--models gives the catalog's sizes, categories and tiers\n",
                  report->objects_without_box, report->objects_without_category,
                  flags.models.empty() ? "" : ", their models not being in --models");
  }
  return report->errors.empty() ? 0 : 2;
}

HL_REGISTER_COMMAND("eval", 45, [](CLI::App& app, int& exit_code) {
  auto flags = NewCommandFlags<EvalFlags>();
  CLI::App* sub = app.add_subcommand("eval", "Quality metrics of layouts (design 7)");
  sub->add_option("--in", flags->in, "The input rooms: SK-format file, folder or .jsonl file")
      ->required();
  sub->add_option("--out", flags->out, "The layout output directory (as written by `layout`)")
      ->required();
  sub->add_option("--models", flags->models, "Model catalog JSON (tiers and categories)");
  sub->add_flag("--json", flags->json, "Print JSON");
  sub->callback([flags, &exit_code] { exit_code = RunEval(*flags); });
});

}  // namespace
}  // namespace hl::cli
