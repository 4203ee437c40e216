// Room shapes, openings and the designer rules of each room type (design 8).
#include <algorithm>
#include <cctype>
#include <cmath>

#include "absl/strings/str_format.h"
#include "core/base/random.h"
#include "core/corpus/corpus.h"
#include "core/corpus/internal/catalog.h"
#include "core/corpus/internal/room_builder.h"

namespace hl::corpus {
namespace {

using geometry::kPi;
using geometry::Vec2;
using internal::GroupPlan;
using internal::Member;
using internal::RoomBuilder;
using internal::RoomType;
using internal::StyleSet;
using scene::Model;
using scene::Transform;

constexpr int kPlacementAttempts = 60;  // wall poses tried per group
constexpr int kRoomAttempts = 4;        // new shapes tried when the main group does not fit

double W(const Model* m) { return m->bbox.Size().x; }
double H(const Model* m) { return m->bbox.Size().y; }
double D(const Model* m) { return m->bbox.Size().z; }

double Round2(double v) { return std::round(v * 20) / 20; }  // 5 cm grid for room sizes

struct RoomSpec {
  double w0, w1, d0, d1;  // size ranges [m]
  double l_shaped;        // share of L-shaped rooms
  double weight;          // share of the corpus
};

constexpr RoomSpec kRoomSpecs[internal::kNumRoomTypes] = {
    {3.2, 5.0, 3.2, 4.8, 0.35, 0.25},   // bedroom
    {4.2, 7.0, 3.8, 5.6, 0.35, 0.20},   // living room
    {3.4, 5.2, 3.0, 4.6, 0.35, 0.15},   // dining room
    {2.8, 4.2, 2.6, 4.0, 0.35, 0.15},   // study
    {2.6, 4.5, 2.4, 4.0, 0.25, 0.125},  // kitchen
    {2.0, 3.2, 1.8, 3.0, 0.0, 0.125},   // bathroom
};

Member At(const Model* model, double x, double z, double theta = 0, double y = 0) {
  return Member{model, Transform{x, y, z, theta}, -1};
}
Member On(const Model* model, int support, double x, double z, double theta = 0) {
  return Member{model, Transform{x, 0, z, theta}, support};
}
GroupPlan Lone(const Model* model, double lift_max = 0.03) {
  GroupPlan g;
  g.members.push_back(At(model, 0, 0));
  g.lift_max = lift_max;
  return g;
}
GroupPlan Hung(const Model* model, double y) {
  GroupPlan g;
  g.members.push_back(At(model, 0, 0, 0, y));
  g.lift_max = 0;
  return g;
}

bool Chance(base::Rng& rng, double p) { return rng.Uniform() < p; }

// The room's main group first, then the optional ones (drawn here), in placement order.
std::vector<GroupPlan> PlanGroups(RoomType type, const StyleSet& s, base::Rng& rng) {
  using namespace internal;
  std::vector<GroupPlan> groups;
  auto m = [&](Category c) { return s.model[c]; };
  switch (type) {
    case kBedroom: {
      const Model* bed = m(kDoubleBed) != nullptr ? m(kDoubleBed) : m(kSingleBed);
      GroupPlan g;
      g.members.push_back(At(bed, 0, 0));
      const Model* ns = m(kNightstand);
      const double gap = 0.04 + 0.04 * s.gap_a;
      const bool both = Chance(rng, 0.85);
      const bool left = both || Chance(rng, 0.5);
      const bool right = both || !left;
      for (double side : {-1.0, 1.0}) {
        if ((side < 0 && !left) || (side > 0 && !right)) continue;
        g.members.push_back(
            At(ns, side * (W(bed) / 2 + gap + W(ns) / 2), -D(bed) / 2 + D(ns) / 2 + 0.03));
        if (Chance(rng, 0.75)) {
          g.members.push_back(On(m(kTableLamp), static_cast<int>(g.members.size()) - 1, 0, -0.02));
        }
      }
      if (Chance(rng, 0.6)) {
        const Model* rug = m(kRug);
        g.members.push_back(At(rug, 0, D(bed) / 2 - D(rug) / 2 + 0.4 + 0.3 * s.gap_b));
      }
      if (Chance(rng, 0.35))
        g.members.push_back(At(m(kBedBench), 0, D(bed) / 2 + 0.06 + D(m(kBedBench)) / 2));
      if (Chance(rng, 0.6)) g.members.push_back(At(m(kPicture), 0, 0, 0, H(bed) + 0.3));
      groups.push_back(std::move(g));
      if (Chance(rng, 0.8)) groups.push_back(Lone(m(kWardrobe), 0.01));
      if (Chance(rng, 0.35)) {
        GroupPlan d;
        const Model* table = m(kDressingTable);
        d.members.push_back(At(table, 0, 0));
        d.members.push_back(
            At(m(kDressingStool), 0, D(table) / 2 + D(m(kDressingStool)) / 2 - 0.12, kPi));
        if (Chance(rng, 0.7)) d.members.push_back(At(m(kMirror), 0, 0, 0, 1.15));
        d.lift_max = 0.01;
        groups.push_back(std::move(d));
      }
      if (Chance(rng, 0.4)) groups.push_back(Lone(m(kPlant), 0.08));
      if (Chance(rng, 0.3)) groups.push_back(Hung(m(kPicture), 1.4));
      break;
    }
    case kLivingRoom: {
      const Model* sofa = m(kSofa);
      const Model* ct = m(kCoffeeTable);
      GroupPlan g;
      g.members.push_back(At(sofa, 0, 0));
      const double z_ct = D(sofa) / 2 + 0.38 + 0.1 * s.gap_a + D(ct) / 2;
      g.members.push_back(At(ct, 0, z_ct));
      if (Chance(rng, 0.75)) g.members.push_back(At(m(kRug), 0, z_ct));
      if (Chance(rng, 0.65)) {
        const Model* arm = m(kArmchair);
        const double x = W(ct) / 2 + 0.3 + D(arm) / 2;
        g.members.push_back(At(arm, x, z_ct, -kPi / 2));
        if (s.variant == 1) g.members.push_back(At(arm, -x, z_ct, kPi / 2));
      }
      if (Chance(rng, 0.5)) {
        const Model* st = m(kSideTable);
        for (double side : {-1.0, 1.0}) {
          g.members.push_back(
              At(st, side * (W(sofa) / 2 + 0.05 + W(st) / 2), -D(sofa) / 2 + D(st) / 2 + 0.05));
          if (Chance(rng, 0.7))
            g.members.push_back(On(m(kTableLamp), static_cast<int>(g.members.size()) - 1, 0, 0));
        }
      }
      if (Chance(rng, 0.85)) {
        const Model* tv_stand = m(kTvStand);
        g.members.push_back(
            At(tv_stand, 0, z_ct + D(ct) / 2 + 0.95 + 0.25 * s.gap_b + D(tv_stand) / 2, kPi));
        if (Chance(rng, 0.9))
          g.members.push_back(On(m(kTv), static_cast<int>(g.members.size()) - 1, 0, 0.03));
      }
      if (Chance(rng, 0.5)) g.members.push_back(At(m(kPicture), 0, 0, 0, 1.3));
      g.lift_max = 0.08;
      groups.push_back(std::move(g));
      if (Chance(rng, 0.5)) groups.push_back(Lone(m(kBookshelf), 0.01));
      if (Chance(rng, 0.5)) groups.push_back(Lone(m(kFloorLamp), 0.1));
      if (Chance(rng, 0.5)) groups.push_back(Lone(m(kPlant), 0.08));
      if (Chance(rng, 0.4)) groups.push_back(Hung(m(kPicture), 1.45));
      break;
    }
    case kDiningRoom: {
      const Model* table = m(kDiningTable);
      const Model* chair = m(kDiningChair);
      GroupPlan g;
      g.members.push_back(At(table, 0, 0));
      const double tuck = 0.10 + 0.06 * s.gap_a;
      const int per_side = W(table) >= 1.55 ? 3 : 2;
      for (double side : {-1.0, 1.0}) {
        for (int k = 0; k < per_side; ++k) {
          const double x = (k - (per_side - 1) / 2.0) * W(table) / per_side;
          g.members.push_back(
              At(chair, x, side * (D(table) / 2 + D(chair) / 2 - tuck), side > 0 ? kPi : 0));
        }
      }
      if (s.variant == 1 && Chance(rng, 0.8)) {
        for (double side : {-1.0, 1.0}) {
          g.members.push_back(
              At(chair, side * (W(table) / 2 + D(chair) / 2 - tuck), 0, -side * kPi / 2));
        }
      }
      if (Chance(rng, 0.6)) g.members.push_back(At(m(kRug), 0, 0));
      if (Chance(rng, 0.6)) g.members.push_back(On(m(kVase), 0, 0.1 * s.gap_b, 0));
      g.lift_min = 0.25;
      g.lift_max = 0.9;
      groups.push_back(std::move(g));
      if (Chance(rng, 0.7)) groups.push_back(Lone(m(kSideboard), 0.01));
      if (Chance(rng, 0.5)) groups.push_back(Hung(m(kPicture), 1.4));
      if (Chance(rng, 0.5)) groups.push_back(Lone(m(kPlant), 0.08));
      break;
    }
    case kStudy: {
      const Model* desk = m(kDesk);
      GroupPlan g;
      g.members.push_back(At(desk, 0, 0));
      if (Chance(rng, 0.95)) {
        const Model* chair = m(kOfficeChair);
        g.members.push_back(
            At(chair, 0.05 * s.gap_b, D(desk) / 2 + D(chair) / 2 - (0.15 + 0.1 * s.gap_a), kPi));
      }
      if (Chance(rng, 0.75)) {
        const Model* laptop = m(kLaptop);
        g.members.push_back(On(laptop, 0, -W(desk) / 2 + W(laptop) / 2 + 0.15, 0.05));
      }
      if (Chance(rng, 0.7)) {
        const Model* lamp = m(kTableLamp);
        g.members.push_back(
            On(lamp, 0, W(desk) / 2 - W(lamp) / 2 - 0.05, -D(desk) / 2 + D(lamp) / 2 + 0.05));
      }
      if (Chance(rng, 0.6)) g.members.push_back(At(m(kPicture), 0, 0, 0, 1.35));
      g.lift_max = 0.03;
      groups.push_back(std::move(g));
      if (Chance(rng, 0.8)) groups.push_back(Lone(m(kBookshelf), 0.01));
      if (Chance(rng, 0.35)) groups.push_back(Lone(m(kBookshelf), 0.01));
      if (Chance(rng, 0.4)) groups.push_back(Lone(m(kArmchair), 0.15));
      if (Chance(rng, 0.4)) groups.push_back(Lone(m(kFloorLamp), 0.1));
      if (Chance(rng, 0.4)) groups.push_back(Lone(m(kPlant), 0.08));
      break;
    }
    case kKitchen: {
      const Model* cabinet = m(kKitchenCabinet);
      GroupPlan g;
      g.members.push_back(At(cabinet, 0, 0));
      if (Chance(rng, 0.85)) {
        const Model* fridge = m(kFridge);
        const double side = s.variant == 1 ? 1.0 : -1.0;
        g.members.push_back(At(fridge, side * (W(cabinet) / 2 + 0.03 + W(fridge) / 2),
                               -D(cabinet) / 2 + D(fridge) / 2 + 0.01));
      }
      if (Chance(rng, 0.3)) g.members.push_back(On(m(kVase), 0, W(cabinet) / 4, 0));
      g.lift_max = 0.01;
      groups.push_back(std::move(g));
      if (Chance(rng, 0.7)) {
        const Model* table = m(kKitchenTable);
        const Model* stool = m(kBarStool);
        GroupPlan t;
        t.members.push_back(At(table, 0, 0));
        const int per_side = s.variant == 1 ? 2 : 1;
        for (double side : {-1.0, 1.0}) {
          for (int k = 0; k < per_side; ++k) {
            const double x = per_side == 1 ? 0 : (k - 0.5) * W(table) / 2;
            t.members.push_back(
                At(stool, x, side * (D(table) / 2 + D(stool) / 2 - 0.08), side > 0 ? kPi : 0));
          }
        }
        t.lift_min = 0.3;
        t.lift_max = 0.8;
        groups.push_back(std::move(t));
      }
      if (Chance(rng, 0.3)) groups.push_back(Lone(m(kPlant), 0.08));
      if (Chance(rng, 0.4)) groups.push_back(Hung(m(kPicture), 1.5));
      break;
    }
    case kBathroom: {
      GroupPlan g;
      g.members.push_back(At(m(kBathroomVanity), 0, 0));
      if (Chance(rng, 0.9)) g.members.push_back(At(m(kMirror), 0, 0, 0, 1.2));
      g.lift_max = 0;
      groups.push_back(std::move(g));
      if (Chance(rng, 0.95)) groups.push_back(Lone(m(kToilet), 0.02));
      if (Chance(rng, 0.7)) groups.push_back(Lone(m(kBathtub), 0.0));
      if (Chance(rng, 0.5)) groups.push_back(Lone(m(kWashingMachine), 0.02));
      if (Chance(rng, 0.25)) groups.push_back(Lone(m(kPlant), 0.05));
      break;
    }
    case kNumRoomTypes:
      break;
  }
  // Largest optional groups first (the main one stays first).
  auto area = [](const GroupPlan& g) {
    double a = 0;
    for (const Member& mm : g.members) {
      if (mm.support < 0 && mm.model->tier == scene::Tier::kFloor) a += W(mm.model) * D(mm.model);
    }
    return a;
  };
  std::stable_sort(groups.begin() + 1, groups.end(),
                   [&](const GroupPlan& a, const GroupPlan& b) { return area(a) > area(b); });
  return groups;
}

geometry::Polygon RoomShape(const RoomSpec& spec, base::Rng& rng) {
  double w = Round2(rng.Uniform(spec.w0, spec.w1));
  double d = Round2(rng.Uniform(spec.d0, spec.d1));
  if (rng.Uniform() < 0.5) std::swap(w, d);
  std::vector<Vec2> v;
  if (rng.Uniform() < spec.l_shaped) {
    // Cut the (w, d) corner, then mirror to put the notch at a random corner.
    const double cw = Round2(w * rng.Uniform(0.3, 0.45));
    const double cd = Round2(d * rng.Uniform(0.3, 0.45));
    v = {{0, 0}, {w, 0}, {w, d - cd}, {w - cw, d - cd}, {w - cw, d}, {0, d}};
    const uint64_t corner = rng.Below(4);
    for (Vec2& p : v) {
      if (corner & 1) p.x = w - p.x;
      if (corner & 2) p.z = d - p.z;
    }
  } else {
    v = {{0, 0}, {w, 0}, {w, d}, {0, d}};
  }
  return geometry::Polygon(std::move(v)).CounterClockwise();
}

void AddOpenings(RoomType type, RoomBuilder& builder, base::Rng& rng) {
  const auto& walls = builder.walls();
  auto try_add = [&](scene::OpeningKind kind, double width, double bottom, double top) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const int wall = static_cast<int>(rng.Below(walls.size()));
      const double room_for = walls[wall].length - width - 0.3;
      if (room_for <= 0) continue;
      const double offset = std::round((0.15 + rng.Uniform() * room_for) * 100) / 100;
      if (builder.AddOpening(kind, wall, offset, width, bottom, top)) return;
    }
  };
  const bool bath = type == internal::kBathroom;
  const int doors = type == internal::kLivingRoom && rng.Uniform() < 0.4 ? 2 : 1;
  for (int i = 0; i < doors; ++i) {
    try_add(scene::OpeningKind::kDoor, bath ? 0.7 : Round2(rng.Uniform(0.8, 0.95)), 0, 2.1);
  }
  const int windows = bath ? (rng.Uniform() < 0.6 ? 1 : 0) : (rng.Uniform() < 0.6 ? 1 : 2);
  for (int i = 0; i < windows; ++i) {
    if (bath) {
      try_add(scene::OpeningKind::kWindow, 0.6, 1.3, 1.9);
    } else {
      try_add(scene::OpeningKind::kWindow, Round2(rng.Uniform(0.8, 1.8)),
              Round2(rng.Uniform(0.8, 0.95)), 2.1);
    }
  }
}

RoomType PickType(base::Rng& rng) {
  double r = rng.Uniform();
  for (int t = 0; t < internal::kNumRoomTypes; ++t) {
    r -= kRoomSpecs[t].weight;
    if (r < 0) return static_cast<RoomType>(t);
  }
  return internal::kBathroom;
}

scene::Room GenerateRoom(const std::string& id, RoomType type, int style, base::Rng& rng) {
  const RoomSpec& spec = kRoomSpecs[type];
  const StyleSet& s = internal::GetCatalogData().styles[type][style];
  for (int attempt = 0;; ++attempt) {
    const double height = Round2(rng.Uniform(2.6, 3.0));
    RoomBuilder builder(id, internal::RoomTypeName(type), RoomShape(spec, rng), height);
    AddOpenings(type, builder, rng);
    std::vector<GroupPlan> groups = PlanGroups(type, s, rng);
    const bool main_placed = builder.PlaceGroup(groups[0], rng, kPlacementAttempts);
    if (main_placed || attempt + 1 >= kRoomAttempts) {
      for (size_t g = 1; g < groups.size(); ++g)
        builder.PlaceGroup(groups[g], rng, kPlacementAttempts);
      return std::move(builder).Finish();
    }
  }
}

}  // namespace

const std::vector<std::string>& CorpusRoomTypes() {
  static const auto* types = [] {
    auto* v = new std::vector<std::string>();
    for (int t = 0; t < internal::kNumRoomTypes; ++t)
      v->push_back(internal::RoomTypeName(static_cast<RoomType>(t)));
    return v;
  }();
  return *types;
}

scene::ModelCatalog CorpusCatalog() { return internal::GetCatalogData().catalog; }

Corpus GenerateCorpus(const CorpusOptions& options) {
  Corpus corpus;
  corpus.catalog = CorpusCatalog();
  const int rooms = std::max(0, options.rooms);
  int digits = 5;
  for (int n = rooms - 1; n >= 100000; n /= 10) ++digits;
  corpus.rooms.reserve(rooms);
  for (int i = 0; i < rooms; ++i) {
    base::Rng rng(base::SeedFor(options.seed, "hyperlayout-corpus", static_cast<uint64_t>(i)));
    const RoomType type = PickType(rng);
    const int style = static_cast<int>(rng.Below(internal::kStylesPerRoomType));
    std::string lower = internal::RoomTypeName(type);
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::string id = absl::StrFormat("r%0*d-%s", digits, i, lower);
    corpus.rooms.push_back(GenerateRoom(id, type, style, rng));
  }
  return corpus;
}

}  // namespace hl::corpus
