// Distributed DEM throughput (issue 16): the settled bed of a checkpoint
// (bench/distributed/settle.sh) advanced for a number of steps by
// parallel::DistributedDem on however many ranks mpirun starts. Prints one
// JSON line (rank 0): wall and process CPU seconds of the timed steps, the
// time in the DEM step, the ghost refresh and the migrations (max over
// ranks), particles owned and ghosts per rank, migrations, bytes sent per
// step and rank, and the bed's state checksum against drift between runs.
// Usage: bench_distributed_dem CHECKPOINT STEPS a b c n1 n2 [MARGIN_FRACTION]
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <optional>
#include <string>
#include <vector>

#include "sqdem/deck.hpp"
#include "sqdem/dem/walls.hpp"
#include "sqdem/io/checkpoint.hpp"
#include "sqdem/parallel/distributed_dem.hpp"
#include "sqdem/registry.hpp"

using namespace sqdem;

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  Kokkos::initialize(argc, argv);
  int status = 0;
  {
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    if (argc < 8) {
      if (rank == 0)
        std::fprintf(stderr, "usage: %s CHECKPOINT STEPS a b c n1 n2 [MARGIN_FRACTION]\n", argv[0]);
      status = 2;
    } else {
      const io::CheckpointData bed = io::read_checkpoint(argv[1]);
      const long steps = std::atol(argv[2]);
      const geometry::SuperQuadric q{std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5]),
                                     std::atof(argv[6]), std::atof(argv[7])};
      const double margin_fraction = argc > 8 ? std::atof(argv[8]) : 0.5;
      // bench/dem/bed.yaml: glass, floor, box periodic in x and y, dt 3.5e-5 s.
      const ContactMaterial glass{2500.0, 1.0e7, 0.3, 0.5, 0.3, 0.0};
      dem::ShapeTable shapes;
      shapes.add(q);
      dem::Wall floor;
      floor.point = {0, 0, 0};
      floor.normal = {0, 0, 1};
      dem::plane_axes(floor.normal, floor.u, floor.v);
      dem::DemOptions o;
      o.dt = 3.5e-5;
      o.skin = 0.25 * 0.5 * shapes.properties[0].dv;
      o.box.lower = {0, 0, 0};
      o.box.upper = {0.1, 0.1, 0.3};
      o.box.periodic = {true, true, false};
      Schema wrapper("bench", "bench");
      wrapper.model("contact", "contact", std::nullopt, "law").is_required();
      const auto deck =
          Deck::load_string("contact: {model: hertz-mindlin}", "bench.yaml", wrapper, Registry::global());
      std::shared_ptr<ContactLaw> law =
          Registry::global().create<ContactLaw>("contact", deck.root().section("contact"));
      parallel::DistributedDemOptions p;
      p.margin = margin_fraction * 0.5 * shapes.properties[0].dv;
      parallel::DistributedDem dem(bed.particles, shapes, {glass}, law, {floor}, o, p);
      MPI_Barrier(MPI_COMM_WORLD);
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      for (long s = 0; s < steps; ++s) dem.step();
      const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      MPI_Barrier(MPI_COMM_WORLD);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto& t = dem.timers();
      double most[5] = {cpu, t.dem, t.ghosts, t.migration, static_cast<double>(t.bytes_sent)};
      MPI_Allreduce(MPI_IN_PLACE, most, 5, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
      long owned = static_cast<long>(dem.owned()), ghosts = static_cast<long>(dem.ghosts());
      std::vector<long> all_owned(static_cast<std::size_t>(ranks)),
          all_ghosts(static_cast<std::size_t>(ranks));
      MPI_Gather(&owned, 1, MPI_LONG, all_owned.data(), 1, MPI_LONG, 0, MPI_COMM_WORLD);
      MPI_Gather(&ghosts, 1, MPI_LONG, all_ghosts.data(), 1, MPI_LONG, 0, MPI_COMM_WORLD);
      const dem::ParticleState final_state = dem.gather(0);
      if (rank == 0) {
        const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), final_state.position);
        double zsum = 0.0;
        for (std::size_t i = 0; i < x.extent(0); ++i) zsum += x(i).z;
        auto list = [](const std::vector<long>& v) {
          std::string s = "[";
          for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + std::to_string(v[k]);
          return s + "]";
        };
        std::printf(
            "{\"ranks\": %d, \"particles\": %zu, \"steps\": %ld, \"wall_s\": %.6g, \"cpu_s_max\": %.6g, "
            "\"dem_s_max\": %.6g, \"ghost_refresh_s_max\": %.6g, \"migration_s_max\": %.6g, "
            "\"bytes_sent_per_step_max\": %.6g, \"migrations\": %ld, \"repartitions\": %ld, \"owned\": %s, "
            "\"ghosts\": %s, \"mean_z\": %.17g}\n",
            ranks, x.extent(0), steps, wall, most[0], most[1], most[2], most[3],
            most[4] / static_cast<double>(steps), dem.migrations(), dem.repartitions(),
            list(all_owned).c_str(), list(all_ghosts).c_str(), zsum / static_cast<double>(x.extent(0)));
      }
    }
  }
  Kokkos::finalize();
  MPI_Finalize();
  return status;
}
