#include "core/render/svg.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace hl::render {
namespace {

// HSV with the golden-angle hue sequence: neighbouring group ids get far-apart hues.
std::string Hsv(double h, double s, double v) {
  const double c = v * s;
  const double hp = std::fmod(h, 360.0) / 60.0;
  const double x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (hp < 1) {
    r = c;
    g = x;
  } else if (hp < 2) {
    r = x;
    g = c;
  } else if (hp < 3) {
    g = c;
    b = x;
  } else if (hp < 4) {
    g = x;
    b = c;
  } else if (hp < 5) {
    r = x;
    b = c;
  } else {
    r = c;
    b = x;
  }
  const double m = v - c;
  auto byte = [&](double u) { return static_cast<int>(std::lround((u + m) * 255)); };
  return absl::StrFormat("#%02x%02x%02x", byte(r), byte(g), byte(b));
}

}  // namespace

std::string EscapeXml(absl::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string GroupColour(int group) {
  return Hsv(std::fmod(37.0 + 137.508 * std::max(group, 0), 360.0), 0.55, 0.85);
}

std::string RenderSvg(const scene::Room& room, const scene::RoomLayout& layout,
                      absl::Span<const Clearance> clearances, absl::Span<const std::string> labels,
                      const SvgOptions& options) {
  const geometry::Aabb2 b = room.shape.Bounds();
  const double k = options.pixels_per_metre;
  const double m = options.margin_m;
  const double width = (b.Width() + 2 * m) * k;
  const double height = (b.Depth() + 2 * m) * k + 20;
  // World (x, z) -> SVG: x right, z up (SVG y grows downwards).
  auto px = [&](double x) { return (x - b.min.x + m) * k; };
  auto py = [&](double z) { return (b.max.z - z + m) * k; };
  auto points = [&](const auto& pts) {
    std::vector<std::string> out;
    out.reserve(pts.size());
    for (const geometry::Vec2& p : pts)
      out.push_back(absl::StrFormat("%.1f,%.1f", px(p.x), py(p.z)));
    return absl::StrJoin(out, " ");
  };
  std::string svg = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f "
      "%.0f\" "
      "font-family=\"sans-serif\">\n",
      width, height, width, height);
  absl::StrAppend(&svg, "<title>", EscapeXml(room.id), "</title>\n");
  absl::StrAppend(
      &svg,
      "<defs><pattern id=\"hatch\" width=\"8\" height=\"8\" patternUnits=\"userSpaceOnUse\" "
      "patternTransform=\"rotate(45)\"><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\"8\" "
      "stroke=\"#c0392b\" stroke-width=\"2\" opacity=\"0.5\"/></pattern></defs>\n");
  absl::StrAppendFormat(&svg,
                        "<polygon class=\"room\" points=\"%s\" fill=\"#f7f4ee\" stroke=\"#333\" "
                        "stroke-width=\"3\"/>\n",
                        points(room.shape.vertices()));
  for (const Clearance& c : clearances) {
    absl::StrAppendFormat(&svg,
                          "<polygon class=\"%s\" points=\"%s\" fill=\"url(#hatch)\" stroke=\"%s\" "
                          "stroke-dasharray=\"4 3\"/>\n",
                          c.door ? "door-clearance" : "window-clearance", points(c.box.Corners()),
                          c.door ? "#c0392b" : "#2980b9");
  }
  for (const scene::Opening& o : room.openings) {
    const bool door = o.kind == scene::OpeningKind::kDoor;
    absl::StrAppendFormat(&svg,
                          "<rect class=\"%s\" x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
                          "fill=\"%s\"/>\n",
                          door ? "door" : "window", px(o.box.min.x), py(o.box.max.z),
                          std::max(2.0, (o.box.max.x - o.box.min.x) * k),
                          std::max(2.0, (o.box.max.z - o.box.min.z) * k),
                          door ? "#c0392b" : "#2980b9");
  }
  std::vector<std::string> unplaced;
  // Rugs first, then floor, surface and wall objects, so smaller things stay visible.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < layout.objects.size() && i < room.objects.size(); ++i) {
      const scene::ObjectLayout& ol = layout.objects[i];
      const bool on_top = ol.transform.y > 0.05;
      if ((pass == 0) == on_top) continue;
      const std::string label = i < labels.size() ? labels[i] : room.objects[i].model_id;
      if (!ol.placed) {
        if (pass == 0) unplaced.push_back(EscapeXml(absl::StrCat(ol.object_id, " (", label, ")")));
        continue;
      }
      const geometry::Obb box =
          scene::Footprint(ol.local_bbox, room.objects[i].scale, ol.transform);
      const geometry::Vec2 front = box.center + box.AxisZ() * box.half.z;
      absl::StrAppendFormat(
          &svg,
          "<g class=\"object\" data-group=\"%d\"><polygon points=\"%s\" fill=\"%s\" "
          "fill-opacity=\"%.2f\" stroke=\"#222\"/>",
          ol.group_id, points(box.Corners()), GroupColour(ol.group_id), on_top ? 0.9 : 0.6);
      absl::StrAppendFormat(
          &svg, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#222\"/>",
          px(box.center.x), py(box.center.z), px(front.x), py(front.z));
      absl::StrAppendFormat(
          &svg,
          "<text x=\"%.1f\" y=\"%.1f\" font-size=\"10\" text-anchor=\"middle\">%s</text>"
          "</g>\n",
          px(box.center.x), py(box.center.z), EscapeXml(label));
    }
  }
  absl::StrAppendFormat(
      &svg, "<text x=\"4\" y=\"%.0f\" font-size=\"12\">%s%s</text>\n", height - 6,
      EscapeXml(room.id),
      unplaced.empty() ? "" : absl::StrCat(" - not placed: ", absl::StrJoin(unplaced, ", ")));
  absl::StrAppend(&svg, "</svg>\n");
  return svg;
}

}  // namespace hl::render
