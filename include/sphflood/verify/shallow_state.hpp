// Depth and velocity at one point: what the shallow-water exact solutions return.
#pragma once

namespace sphflood::verify {

struct ShallowState1D {
  double h = 0.0;  // depth, m
  double u = 0.0;  // velocity, m s^-1
};

struct ShallowState2D {
  double h = 0.0;  // depth, m
  double u = 0.0;  // x velocity, m s^-1
  double v = 0.0;  // y velocity, m s^-1
};

}  // namespace sphflood::verify
