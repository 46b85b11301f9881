#pragma once
// Checkpoint and restart (DESIGN.md "A run directory": checkpoints/).
//
// A checkpoint is one HDF5 file with everything needed to continue a run
// bit-for-bit: every view of the ParticleState (doubles stored without
// conversion, so they read back bit-exact), time, step, the RNG state as
// an opaque string, and named extra arrays that other modules fill with
// their own state (the DEM loop's contact history: pair ids, tangential
// springs, narrow-phase warm starts) without this module knowing its types.
//
// Layout: root attributes format = "sqdem-checkpoint", version (2), time,
// step, ranks (how many wrote it), particle_rows ("solver": one solver's
// rows in its own order, which its row-indexed contact history needs;
// "by-rank": each rank's owned rows one rank after another, NOT in id
// order, and the reader sorts them by id); /rng_state (uint8 bytes);
// /deck; /particles/<field> for every field of
// dem::for_each_particle_field (particle_state.hpp), today (position, velocity,
// angular_velocity, force, torque, inertia: N x 3 float64; orientation:
// N x 4 float64 [q0 q1 q2 q3]; mass: N float64; image: N x 3 int32;
// shape, material, colour: N int32; id: N int64); /extra/<name> in the
// order given (an array spread over the ranks by rows carries the
// attribute rank_rows: the rows each writing rank gave, in rank order).
//
// On several MPI ranks the file is one, written collectively (MPI-IO) by
// every rank of the communicator: each rank its owned particle rows at the
// offset of an exclusive scan of the row counts, each ExtraArray as its
// `spread` says (the gas fields as slabs of planes in global order), and
// what every rank holds alike (rng, deck, schedules) from rank 0. Version 1
// files (one writer) are still read.
//
// The file is written to "<path>.tmp" and renamed onto <path> after its
// data reached the disk, so a crash or a failed write leaves the previous
// checkpoint intact.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <mpi.h>

#include "sqdem/dem/particle_state.hpp"

namespace sqdem::io {

// A row-major array of doubles or 64-bit integers with its shape (an empty
// shape is a scalar). The product of `shape` must equal the value count.
struct ExtraArray {
  std::string name;  // non-empty, no '/', unique within a checkpoint
  std::vector<std::size_t> shape;
  std::variant<std::vector<double>, std::vector<std::int64_t>> values;

  // How the ranks of a collective write share it (ignored on one rank):
  //  shared: every rank holds the same array; rank 0's is written.
  //  rows:   each rank holds some rows (along shape[0], the other extents
  //          alike); the file holds all of them, rank after rank.
  //  placed: each rank holds rows [row_offset, row_offset + shape[0]) of an
  //          array of global_rows rows; the ranks' blocks tile it (gas slabs).
  enum class Spread { shared, rows, placed };
  Spread spread = Spread::shared;
  std::size_t row_offset = 0, global_rows = 0;  // placed only
  // Read back: the rows each rank wrote, of an array spread by rows (empty otherwise).
  std::vector<std::size_t> rank_rows;

  static ExtraArray doubles(std::string name, std::vector<std::size_t> shape, std::vector<double> values);
  static ExtraArray integers(std::string name, std::vector<std::size_t> shape,
                             std::vector<std::int64_t> values);
  bool holds_doubles() const { return std::holds_alternative<std::vector<double>>(values); }
  // The values; throws std::runtime_error naming the array if it holds the other type.
  const std::vector<double>& as_doubles() const;
  const std::vector<std::int64_t>& as_integers() const;
};

struct CheckpointData {
  dem::ParticleState particles;
  double time = 0.0;  // [s]
  long step = 0;
  std::string rng_state;  // opaque bytes, e.g. `std::ostringstream() << std::mt19937_64`
  std::vector<ExtraArray> extras;
  // The resolved deck the run was started from (/deck, uint8 bytes; empty in
  // older checkpoints): a restart refuses a deck that changes the physics.
  std::string deck;
  // The particles (and the id-keyed history in extras) are this rank's own
  // rows of a distributed run: a collective write puts every rank's rows in
  // the file ("by-rank"), and the reader sorts the particles by id.
  bool particles_by_rank = false;
  int ranks = 1;  // read back: how many ranks wrote the file

  // The extra array called `name`, or nullptr.
  const ExtraArray* find_extra(const std::string& name) const;
};

// Writes atomically (see above); collective over `comm` (every rank passes
// its part). Throws std::runtime_error naming `path` (and the HDF5/OS
// reason) if anything fails, on every rank; then <path> is untouched and no
// temporary file is left behind.
void write_checkpoint(const std::filesystem::path& path, const CheckpointData& data,
                      MPI_Comm comm = MPI_COMM_SELF);
// Reads a whole checkpoint into fresh device views (one process; every rank
// of a restart reads it). "by-rank" particles come back sorted by id.
// Throws std::runtime_error naming the file and the dataset on a missing,
// mistyped or misshapen entry.
CheckpointData read_checkpoint(const std::filesystem::path& path);

// <run>/checkpoints/checkpoint_<step, 10 digits>.h5
std::filesystem::path checkpoint_path(const std::filesystem::path& run_dir, long step);
// The checkpoint with the highest step in <run>/checkpoints/, if any.
std::optional<std::filesystem::path> latest_checkpoint(const std::filesystem::path& run_dir);

// Every checkpoint_<step>.h5 of <run>/checkpoints/, newest first.
std::vector<std::filesystem::path> checkpoints_newest_first(const std::filesystem::path& run_dir);

// SIGINT/SIGTERM handlers that only record the request (async-signal-safe:
// one lock-free atomic exchange), so the loop can write a checkpoint at the
// end of the current step and exit cleanly. A second SIGINT or SIGTERM
// while a request is pending takes the signal's default action at once,
// so a run that is stuck still ends. Safe to call more than once.
void install_checkpoint_signal_handlers();
// True once SIGINT or SIGTERM arrived after install_checkpoint_signal_handlers().
bool checkpoint_requested();
// The signal number that asked for the checkpoint (0 if none).
int checkpoint_signal();
// Forgets a handled request (tests, or a loop that continues after it).
void clear_checkpoint_request();

}  // namespace sqdem::io
