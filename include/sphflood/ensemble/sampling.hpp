// Ensemble sampling: the [ensemble] keys parsed into a plan, Latin hypercube or Monte Carlo
// points in the unit cube, and the inverse-CDF transforms that turn them into scene values.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/scene/scene.hpp"

namespace sphflood::ensemble {

enum class Distribution { kUniform, kNormal, kLognormal, kChoice };

// One varied scene key: `key=uniform(lo,hi)`, `normal(mean,sd)`, `lognormal(median,sigma)`
// (ln X ~ N(ln median, sigma^2)) or `choice(v1,v2,...)`.
struct VariedKey {
  std::string key;
  Distribution distribution = Distribution::kUniform;
  std::vector<double> params;  // lo, hi | mean, sd | median, sigma | the values
  bool integer = false;        // an integer key: the draw is rounded to the nearest integer
};

enum class Sampling { kLatinHypercube, kMonteCarlo };

// The ensemble as its scene keys give it.
struct EnsemblePlan {
  std::int64_t members = 0;
  std::uint64_t seed = 0;
  Sampling sampling = Sampling::kLatinHypercube;
  std::vector<VariedKey> varied;
  bool source_disc = false;    // the first source's centre drawn uniformly from this disc
  Vec2 disc_centre{0.0, 0.0};  // map coordinates (m)
  double disc_radius = 0.0;    // m
  std::vector<Vec2> source_polygon;  // or from this polygon (map coordinates, >= 3 vertices)
  std::vector<double> depth_thresholds;          // m
  std::vector<double> concentration_thresholds;  // kg/m^3
  bool member_snapshots = false;
  bool moves_source() const { return source_disc || !source_polygon.empty(); }
  // Unit-cube dimensions: one per varied key, then two for the source point.
  std::size_t dimensions() const { return varied.size() + (moves_source() ? 2 : 0); }
};

// Reads the ensemble.* keys of a resolved scene. InputError naming the key, the entry and the
// fix for an unknown or non-numeric key, an unknown distribution, wrong parameter counts, a
// non-positive sd/sigma/radius, lo >= hi or a malformed threshold list.
EnsemblePlan parse_plan(const scene::Scene& scene);

// One member's values: the varied keys in plan order, then the source centre when drawn.
struct MemberValues {
  std::vector<double> values;
  Vec2 source{0.0, 0.0};
};

// Points in (0, 1)^D for members 0 ... M-1 from std::mt19937_64(seed) with explicit transforms
// (no std:: distribution, whose algorithms differ between standard libraries). Latin
// hypercube: u_id = (pi_d(i) + U_id) / M with pi_d a Fisher-Yates permutation per dimension
// [McKay, Beckman & Conover 1979]; Monte Carlo: u_id = U_id. Row-major M x D.
std::vector<double> unit_samples(Sampling sampling, std::int64_t members, std::size_t dims, std::uint64_t seed);

// Every member's values: unit_samples mapped through each key's inverse CDF, the disc point by
// r = R sqrt(u1), theta = 2 pi u2 (uniform over the disc's area), the polygon point by
// polygon_point.
std::vector<MemberValues> sample_members(const EnsemblePlan& plan);

// A simple polygon cut into triangles by ear clipping (either orientation); InputError for
// fewer than 3 vertices, zero area or a self-intersecting outline.
std::vector<std::array<Vec2, 3>> triangulate(const std::vector<Vec2>& polygon);

// The point of (u1, u2) in (0, 1)^2 uniform over the triangles' area, measure-preserving so
// that a Latin hypercube stays stratified: u1 picks the triangle by cumulative area and, rescaled
// within it to v, with u2 gives (1 - sqrt v) A + sqrt v (1 - u2) B + sqrt v u2 C.
Vec2 polygon_point(const std::vector<std::array<Vec2, 3>>& triangles, double u1, double u2);

// Standard normal quantile Phi^-1(u), u in (0, 1): bisection on Phi(x) = erfc(-x / sqrt 2) / 2
// to the last bit (deterministic; erfc is correctly rounded to within an ulp in glibc).
double normal_quantile(double u);

// The value of one key at unit coordinate u.
double transform(const VariedKey& v, double u);

// A member's value as scene text that reads back bit for bit ("%.17g"; integers whole).
std::string value_text(const VariedKey& v, double value);

}  // namespace sphflood::ensemble
