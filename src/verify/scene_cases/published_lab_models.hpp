// The published numerical results the laboratory case is judged against: Kratos
// ShallowWaterApplication runs of the UCL isolated-obstacle dam break (KratosMultiphysics/Examples,
// branch shallow/add-res-files, commit 25ab09c575ae569a577e88aa4c159702ed2ab0fd,
// shallow_water/use_cases/experiment/data/results/), scored against the measurements of
// Soares-Frazao and Zech (2007) with this case's metric by scripts/score_published_lab_models.py.
#pragma once

#include <array>
#include <string_view>

namespace sphflood::verify::lab {

// One published run's gauge scores: RMS (m) at G1-G6 and front arrival (s, 0.01 m above the
// run's initial downstream state) at G1-G5.
struct PublishedLabModel {
  std::string_view name;
  std::array<double, 6> rms_m;
  std::array<double, 5> arrival_s;
  double mean_rms_m;
};

// Dry bed, mesh `experiment_0.1`; FC flux correction, GJ gradient jump, RV residual viscosity shock capturing.
inline constexpr std::array<PublishedLabModel, 3> kPublishedLabModels{{
    {"Kratos FC", {0.0306, 0.0290, 0.0204, 0.0234, 0.0230, 0.0070}, {1.617, 1.425, 2.432, 2.311, 3.774}, 0.0222},
    {"Kratos GJ", {0.0272, 0.0289, 0.0222, 0.0220, 0.0210, 0.0065}, {1.702, 1.411, 2.558, 2.296, 3.946}, 0.0213},
    {"Kratos RV", {0.0271, 0.0498, 0.0201, 0.0211, 0.0272, 0.0050}, {1.680, 1.408, 2.511, 2.324, 3.912}, 0.0250},
}};

// The published run with the lowest mean gauge RMS: the bar the issue sets for this case.
inline constexpr const PublishedLabModel& best_published_lab_model() { return kPublishedLabModels[1]; }

}  // namespace sphflood::verify::lab
