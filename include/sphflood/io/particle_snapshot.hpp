// Particle snapshots for ParaView: per-particle datasets in HDF5 plus an XDMF Polyvertex descriptor.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "sphflood/core/types.hpp"

namespace sphflood::io {

// One per-particle quantity, as the writer sees it: a name (a dataset and XDMF attribute name:
// letters, digits, '_', '-', '.'; not x, y, z or connectivity), its unit (SI, e.g. "m", "m s-1", "kg m-3") and
// one value per particle. The span does not own the values: they must outlive the write.
struct SnapshotField {
  std::string name;
  std::string unit;
  std::span<const double> values;
};

// What one snapshot holds. Positions are the solver's local coordinates (terrain::GeoReference):
// the writer adds `origin` back, so the file is in map coordinates and lines up with the
// GeoTIFF outputs in ParaView or QGIS.
struct ParticleSnapshot {
  double time = 0.0;             // s since the start of the run
  Vec2 origin{0.0, 0.0};         // map coordinates of local (0, 0) (GeoReference::origin)
  std::span<const double> x;     // m, local
  std::span<const double> y;     // m, local
  // Optional, one value per particle or empty: z = bed + depth (the water surface) when given,
  // so particles sit on the terrain in 3-D views; z = 0 where both are empty.
  std::span<const double> bed;    // m, bed elevation under each particle
  std::span<const double> depth;  // m, water depth
  std::vector<SnapshotField> fields;
  std::string crs_wkt;  // optional: stored as an attribute, for tools that read it
};

// Writes `h5` (the caller names it, e.g. "particles_t000600.h5") and, beside it, the XDMF file of
// the same stem ("particles_t000600.xdmf") that ParaView's XDMF readers open.
//
// HDF5 layout (root group): float64 1-D datasets x, y, z (map coordinates, m) and one per field,
// each with a string attribute "units"; int64 N x 1 dataset connectivity = 0 .. N-1; root
// attributes time (s), particle_count, software and, when given, crs_wkt. bed and depth are not
// stored unless they are also in `fields`.
// XDMF (version 3.0, readable by the Xdmf2 reader too): one Uniform grid with a Time value, a
// Polyvertex topology of N elements of one node each with that explicit connectivity (ParaView's
// Xdmf3 reader makes no cells without it), X_Y_Z geometry from the three datasets and each field
// as a scalar node attribute with its unit as Information, all referring to the .h5 by its file
// name (so the pair can be moved together).
//
// Both files are written under hidden temporary names in the destination folder and renamed when
// complete, HDF5 first, so the .xdmf never names a missing or half-written .h5. Throws Error
// before writing anything when a span length differs from x.size() or a field name is invalid or
// repeated; Error (kBadInput) naming the path when HDF5 or the file system fails. Not to be called
// concurrently with other HDF5 work (the Debian HDF5 library is not thread-safe).
void write_particle_snapshot(const std::filesystem::path& h5, const ParticleSnapshot& snapshot);

// The XDMF path written beside `h5`: same folder and stem, extension ".xdmf".
std::filesystem::path xdmf_path_for(const std::filesystem::path& h5);

}  // namespace sphflood::io
