#pragma once
// Moving particles between MPI ranks (issue 16, docs/distributed-dem.md):
// whole rows of a ParticleState, every field of for_each_particle_field
// (particle_state.hpp) bit for bit, so what migrates or is copied as a ghost
// is what a checkpoint stores; and the byte exchange under it.
#include <mpi.h>

#include <cstddef>
#include <vector>

#include "sqdem/dem/particle_state.hpp"

namespace sqdem::parallel {

// Which fields are packed: all, or those a DEM step writes
// (ParticleFieldInfo::stepped): the ghost refresh, whose copies keep the
// others from the migration that made them.
enum class PackedFields { all, stepped };

// The given rows of `state`, field by field in the list's order.
std::vector<char> pack_particles(const dem::ParticleState& state, const std::vector<std::size_t>& rows,
                                 PackedFields fields = PackedFields::all);
// Bytes of one packed particle.
std::size_t packed_size(PackedFields fields = PackedFields::all);
// `count` particles from pack_particles' bytes of all fields (throws on a size mismatch).
dem::ParticleState unpack_particles(const std::vector<char>& bytes, std::size_t count);
// Overwrites rows `rows` of `state` with packed particles (ghost refresh).
void unpack_particles_into(const std::vector<char>& bytes, dem::ParticleState& state,
                           const std::vector<std::size_t>& rows, PackedFields fields = PackedFields::all);

// send[r] goes to rank r (collective over comm, itself included); returns
// what each rank sent here, indexed by source rank.
std::vector<std::vector<char>> exchange_bytes(const std::vector<std::vector<char>>& send, MPI_Comm comm);

// send[r] are rows of `state` for rank r; returns the particles received,
// in the order of the source ranks and, within one, of its rows.
dem::ParticleState exchange_particles(const dem::ParticleState& state,
                                      const std::vector<std::vector<std::size_t>>& send, MPI_Comm comm);

// Concatenates states (every field).
dem::ParticleState concatenate(const std::vector<dem::ParticleState>& parts);

}  // namespace sqdem::parallel
