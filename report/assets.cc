#include "report/assets.h"

// Each file is placed in .rodata by the assembler (.incbin) between the symbols NAME and NAME_end;
// the paths come from report/CMakeLists.txt (HL_ASSET_*), which also recompiles this file when one
// of them changes.
#define HL_EMBED(name, path)                                                         \
  asm(".section .rodata\n.balign 16\n.global " #name "\n" #name ":\n.incbin \"" path \
      "\"\n.global " #name "_end\n" #name "_end:\n.byte 0\n.previous\n")

HL_EMBED(hl_asset_three, HL_ASSET_THREE);
HL_EMBED(hl_asset_orbit, HL_ASSET_ORBIT);
HL_EMBED(hl_asset_three_copyright, HL_ASSET_THREE_COPYRIGHT);
HL_EMBED(hl_asset_report_js, HL_ASSET_REPORT_JS);
HL_EMBED(hl_asset_report_css, HL_ASSET_REPORT_CSS);

extern "C" {
extern const char hl_asset_three[], hl_asset_three_end[];
extern const char hl_asset_orbit[], hl_asset_orbit_end[];
extern const char hl_asset_three_copyright[], hl_asset_three_copyright_end[];
extern const char hl_asset_report_js[], hl_asset_report_js_end[];
extern const char hl_asset_report_css[], hl_asset_report_css_end[];
}

namespace hl::report {
namespace {

absl::string_view Between(const char* begin, const char* end) {
  return {begin, static_cast<size_t>(end - begin)};
}

}  // namespace

absl::Span<const Asset> Assets() {
  static const Asset assets[] = {
      {"vendor/three.min.js", Between(hl_asset_three, hl_asset_three_end)},
      {"vendor/OrbitControls.js", Between(hl_asset_orbit, hl_asset_orbit_end)},
      {"vendor/three-copyright.txt",
       Between(hl_asset_three_copyright, hl_asset_three_copyright_end)},
      {"report.js", Between(hl_asset_report_js, hl_asset_report_js_end)},
      {"report.css", Between(hl_asset_report_css, hl_asset_report_css_end)},
  };
  return assets;
}

}  // namespace hl::report
