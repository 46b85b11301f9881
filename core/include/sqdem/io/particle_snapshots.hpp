#pragma once
// Particle snapshots of a run directory (DESIGN.md "A run directory"):
//
//   <run>/particles/snapshot_<step, 10 digits>.h5   one HDF5 file per snapshot
//   <run>/particles.xmf                             XDMF 3 temporal collection
//
// Each snapshot file holds, for N particles (row-major, float64 unless
// stated): position (N x 3) [m], velocity (N x 3) [m/s], angular_velocity
// (N x 3, world frame) [rad/s], quaternion (N x 4, scalar first, body ->
// world), semi_axes (N x 3: a b c) [m], exponents (N x 2: n1 n2), id (N,
// int64), colour (N, int32), shape (N, int32), image (N x 3, int32), the
// shape table shape_table (S x 5: a b c n1 n2), and the root attributes
// time [s] and step. particles.xmf names every snapshot as one Polyvertex
// grid so ParaView opens the whole series; it is rewritten (temporary file,
// then rename) after each snapshot, so it is valid at any moment of a run.
// The writer takes the particle datasets from the fields of
// dem::for_each_particle_field that have a snapshot name.
//
// On several MPI ranks the file is one, written collectively (MPI-IO): each
// rank passes its owned particles and they are written rank after rank
// (not in id order; the id dataset says which is which), and rank 0 keeps
// particles.xmf.
#include <Kokkos_Core.hpp>
#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <vector>

#include "sqdem/dem/particle_state.hpp"
#include "sqdem/geometry/superquadric.hpp"
#include "sqdem/observer.hpp"

namespace sqdem::io {

// One snapshot on disk.
struct SnapshotEntry {
  double time = 0.0;  // [s]
  long step = 0;
  std::size_t particles = 0;
  std::filesystem::path file;  // absolute or as given: <run>/particles/snapshot_....h5
};

class SnapshotWriter {
 public:
  // `shapes` is indexed by ParticleState::shape. Creates <run>/particles/.
  // Snapshots already in the directory (an earlier part of a restarted
  // run) stay in particles.xmf. Every rank of `comm` makes one, with the
  // same run_dir (collective).
  SnapshotWriter(std::filesystem::path run_dir, std::vector<geometry::SuperQuadric> shapes,
                 MPI_Comm comm = MPI_COMM_SELF);

  // Writes particles/snapshot_<step>.h5 (`state`: this rank's particles;
  // collective) and rewrites particles.xmf.
  // Snapshots at this step or later (left by a run that is being redone
  // from a checkpoint) are deleted first, so the series stays ordered in
  // time. A shape index outside the table is an error naming the particle;
  // so is a time not later than the previous snapshot's.
  // Returns the snapshot's path.
  std::filesystem::path write(const dem::ParticleState& state, double time, long step);

  const std::vector<SnapshotEntry>& snapshots() const { return entries_; }
  const std::filesystem::path& run_dir() const { return run_dir_; }

 private:
  void write_xdmf() const;
  std::filesystem::path run_dir_;
  std::vector<geometry::SuperQuadric> shapes_;
  MPI_Comm comm_;
  int rank_ = 0;
  std::vector<SnapshotEntry> entries_;
};

// Path of snapshot `step` in a run directory.
std::filesystem::path snapshot_path(const std::filesystem::path& run_dir, long step);

// The snapshots of a run directory in time order (ties by step); reads only
// the attributes of each file. An empty vector if there are none.
std::vector<SnapshotEntry> list_snapshots(const std::filesystem::path& run_dir);

// One snapshot loaded on the host. Owns its data; frame() hands out a
// ParticleFrame viewing it (valid while this object lives).
struct Snapshot {
  using Host = Kokkos::HostSpace;
  double time = 0.0;
  long step = 0;
  Kokkos::View<double*[3], Host> position, velocity, angular_velocity, semi_axes;
  Kokkos::View<double* [4], Host> quaternion;
  Kokkos::View<double* [2], Host> exponents;
  Kokkos::View<int* [3], Host> image;
  Kokkos::View<int*, Host> shape, colour;
  Kokkos::View<std::int64_t*, Host> id;
  std::vector<geometry::SuperQuadric> shape_table;

  std::size_t size() const { return id.extent(0); }
  // ParticleFrame for observers; shape_volume is computed from the stored
  // shape table (geometry::superquadric_volume).
  ParticleFrame frame(const Box& box) const;
};

// Loads one snapshot file; errors name the file and the dataset.
Snapshot read_snapshot(const std::filesystem::path& file);

}  // namespace sqdem::io
