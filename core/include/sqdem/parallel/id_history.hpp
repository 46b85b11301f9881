#pragma once
// Contact history keyed by particle ids (issue 16, docs/distributed-dem.md):
// what a particle carries when it migrates to another rank, and what a
// checkpoint written on N ranks holds so that it restarts on any number of
// ranks. DemSolver::history() indexes its arrays by row (its own neighbour
// list on its own order); these translate them to ids and back.
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "sqdem/dem/dem_solver.hpp"
#include "sqdem/io/checkpoint.hpp"

namespace sqdem::parallel {

using IdPair = std::pair<std::int64_t, std::int64_t>;  // (id of row i, id of row j) of a listed pair, i < j

struct IdHistory {
  std::map<IdPair, std::pair<contact::PairState, Vec3>> pairs;  // narrow-phase state, tangential spring
  std::map<std::int64_t, std::vector<Vec3>> wall_springs;         // one per wall
  std::map<std::int64_t, Vec3> external_force;                    // drag and pressure force [N], held over sub-steps
  std::vector<Vec3> wall_impulse;                                 // per wall [N s]; empty: unchanged

  // Adds what `other` has and this lacks (an entry already here is kept).
  void merge(IdHistory&& other);
};

// The history of `solver` that concerns the rows `rows` (a pair: if either
// of its rows is one of them), by id, with the solver's wall impulse.
IdHistory take_history(const dem::DemSolver& solver, const std::vector<std::size_t>& rows);
// The same for several sets of rows at once (one per destination rank).
std::vector<IdHistory> take_histories(const dem::DemSolver& solver,
                                      const std::vector<std::vector<std::size_t>>& row_sets);
// Puts `history` back into a solver built afresh on its particles: each pair
// of its own list that has an entry gets it (its carried gap cleared: that
// was measured against another solver's travel, so the pair is solved
// afresh), the wall springs and external forces by id, the wall impulse.
void apply_history(dem::DemSolver& solver, const IdHistory& history);

// `history` by row of `particles` (in id order), for DemSolver::replace_particles.
dem::DemSolver::ContactHistory contact_history_by_row(const dem::ParticleState& particles, const IdHistory& history,
                                                      std::size_t walls);
// The external forces of `history` by id (zero for the particles it lacks).
void set_external_forces(dem::DemSolver& solver, const IdHistory& history);

// Bytes for MPI messages, and back.
std::vector<char> pack_history(const IdHistory& history);
IdHistory unpack_history(const std::vector<char>& bytes);

// Checkpoint arrays (names "id_history_*") and back; has_id_history tells a
// checkpoint of a distributed run from one of a single solver.
std::vector<io::ExtraArray> history_arrays(const IdHistory& history);
bool has_id_history(const io::CheckpointData& checkpoint);
// With `only` (sorted ids): just the entries of those particles.
IdHistory history_from_arrays(const io::CheckpointData& checkpoint, const std::vector<std::int64_t>* only = nullptr);
// Throws if the checkpoint's contact history was stored by a build whose
// PairState or CandidatePair layout differs from this one's (raw bytes).
void check_history_layout(const io::CheckpointData& checkpoint);
// The history of a single solver's checkpoint (DemSolver::history(), by
// row), by id: what take_history() of that solver restored would give,
// without building it (a run on N ranks from a bed settled on one).
IdHistory history_from_rows(const io::CheckpointData& checkpoint, const std::vector<std::int64_t>* only = nullptr);

}  // namespace sqdem::parallel
