#include "sqdem/parallel/particle_exchange.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include "sqdem/dem/particle_fields.hpp"

namespace sqdem::parallel {

namespace {

bool packed(const dem::ParticleFieldInfo& f, PackedFields fields) {
  return fields == PackedFields::all || f.stepped;
}

}  // namespace

std::vector<char> pack_particles(const dem::ParticleState& state, const std::vector<std::size_t>& rows,
                                 PackedFields fields) {
  std::vector<char> out;
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo& f, const auto& view) {
        if (!packed(f, fields)) return;
        const auto values = dem::field_rows(view, rows);
        const std::size_t bytes = values.size() * sizeof(values[0]);
        const std::size_t at = out.size();
        out.resize(at + bytes);
        if (bytes) std::memcpy(out.data() + at, values.data(), bytes);
      },
      state);
  return out;
}

std::size_t packed_size(PackedFields fields) {
  static const std::size_t all = pack_particles(dem::ParticleState(1), {0}, PackedFields::all).size();
  static const std::size_t stepped = pack_particles(dem::ParticleState(1), {0}, PackedFields::stepped).size();
  return fields == PackedFields::all ? all : stepped;
}

namespace {

// Reads field after field from `bytes` into host vectors and hands each to `use`.
template <class Use>
void read_fields(const std::vector<char>& bytes, std::size_t count, dem::ParticleState& shape_of,
                 PackedFields fields, Use&& use) {
  std::size_t at = 0;
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo& f, auto& view) {
        if (!packed(f, fields)) return;
        using View = std::decay_t<decltype(view)>;
        using Scalar = dem::ParticleFieldScalar<View>;
        std::vector<Scalar> values(count * static_cast<std::size_t>(dem::particle_field_components<View>));
        const std::size_t n = values.size() * sizeof(Scalar);
        if (at + n > bytes.size())
          throw std::runtime_error(std::string("packed particles end inside field ") + f.name);
        if (n) std::memcpy(values.data(), bytes.data() + at, n);
        at += n;
        use(view, values);
      },
      shape_of);
  if (at != bytes.size()) throw std::runtime_error("packed particles hold more bytes than their count");
}

}  // namespace

dem::ParticleState unpack_particles(const std::vector<char>& bytes, std::size_t count) {
  dem::ParticleState state(count);
  read_fields(bytes, count, state, PackedFields::all,
              [](auto& view, const auto& values) { dem::set_field_rows(view, values); });
  return state;
}

void unpack_particles_into(const std::vector<char>& bytes, dem::ParticleState& state,
                           const std::vector<std::size_t>& rows, PackedFields fields) {
  read_fields(bytes, rows.size(), state, fields, [&](auto& view, const auto& values) {
    using View = std::decay_t<decltype(view)>;
    using Traits = dem::ParticleFieldTraits<View>;
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
    for (std::size_t k = 0; k < rows.size(); ++k)
      for (int c = 0; c < Traits::components; ++c)
        Traits::set(h, rows[k], c, values[k * Traits::components + static_cast<std::size_t>(c)]);
    Kokkos::deep_copy(view, h);
  });
}

std::vector<std::vector<char>> exchange_bytes(const std::vector<std::vector<char>>& send, MPI_Comm comm) {
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  if (static_cast<int>(send.size()) != ranks)
    throw std::invalid_argument("exchange_bytes: one buffer per rank");
  std::vector<long long> send_count(static_cast<std::size_t>(ranks)),
      recv_count(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r)
    send_count[static_cast<std::size_t>(r)] =
        static_cast<long long>(send[static_cast<std::size_t>(r)].size());
  MPI_Alltoall(send_count.data(), 1, MPI_LONG_LONG, recv_count.data(), 1, MPI_LONG_LONG, comm);
  std::vector<int> sc(static_cast<std::size_t>(ranks)), sd(static_cast<std::size_t>(ranks)),
      rc(static_cast<std::size_t>(ranks)), rd(static_cast<std::size_t>(ranks));
  std::vector<char> out_buffer, in_buffer;
  long long s_total = 0, r_total = 0;
  for (std::size_t r = 0; r < sc.size(); ++r) {
    if (send_count[r] > (1LL << 30) || recv_count[r] > (1LL << 30))
      throw std::runtime_error("exchange_bytes: more than 1 GiB for one rank in one exchange");
    sd[r] = static_cast<int>(s_total);
    rd[r] = static_cast<int>(r_total);
    sc[r] = static_cast<int>(send_count[r]);
    rc[r] = static_cast<int>(recv_count[r]);
    s_total += send_count[r];
    r_total += recv_count[r];
  }
  if (s_total > (1LL << 31) - 1 || r_total > (1LL << 31) - 1)
    throw std::runtime_error("exchange_bytes: more than 2 GiB in one exchange");
  out_buffer.resize(static_cast<std::size_t>(s_total));
  for (std::size_t r = 0; r < sc.size(); ++r)
    if (sc[r]) std::memcpy(out_buffer.data() + sd[r], send[r].data(), send[r].size());
  in_buffer.resize(static_cast<std::size_t>(r_total));
  MPI_Alltoallv(out_buffer.data(), sc.data(), sd.data(), MPI_CHAR, in_buffer.data(), rc.data(), rd.data(),
                MPI_CHAR, comm);
  std::vector<std::vector<char>> received(static_cast<std::size_t>(ranks));
  for (std::size_t r = 0; r < rc.size(); ++r)
    received[r].assign(in_buffer.begin() + rd[r], in_buffer.begin() + rd[r] + rc[r]);
  return received;
}

dem::ParticleState concatenate(const std::vector<dem::ParticleState>& parts) {
  std::size_t total = 0;
  for (const auto& p : parts) total += p.size();
  dem::ParticleState out(total);
  std::size_t offset = 0;
  for (const auto& p : parts) {
    const auto range = std::make_pair(offset, offset + p.size());
    dem::for_each_particle_field(
        [&](const dem::ParticleFieldInfo&, auto& to, const auto& from) {
          if (from.extent(0) == 0) return;
          if constexpr (std::decay_t<decltype(to)>::rank == 1)
            Kokkos::deep_copy(Kokkos::subview(to, range), from);
          else
            Kokkos::deep_copy(Kokkos::subview(to, range, Kokkos::ALL), from);
        },
        out, p);
    offset += p.size();
  }
  return out;
}

dem::ParticleState exchange_particles(const dem::ParticleState& state,
                                      const std::vector<std::vector<std::size_t>>& send, MPI_Comm comm) {
  std::vector<std::vector<char>> out(send.size());
  for (std::size_t r = 0; r < send.size(); ++r) out[r] = pack_particles(state, send[r]);
  const auto in = exchange_bytes(out, comm);
  std::vector<dem::ParticleState> parts;
  // Each packed particle has the same byte size: the count follows from it.
  const std::size_t per = packed_size();
  for (const auto& bytes : in) parts.push_back(unpack_particles(bytes, bytes.size() / per));
  return concatenate(parts);
}

}  // namespace sqdem::parallel
