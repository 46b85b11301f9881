#pragma once
// HDF5 snapshots of the gas fields for ParaView: <run_dir>/fields/fields_<step>.h5
// with cell-centred datasets eps_g (nz, ny, nx), u_g (nz, ny, nx, 3; face
// velocities averaged to the centres) and p (nz, ny, nx), plus the XDMF index
// <run_dir>/fields.xmf (a temporal collection of 3DCoRectMesh grids with
// Center="Cell" attributes), rewritten after every snapshot so a run that
// stops early still opens. One file whatever the rank count: every rank
// writes its slab of k-planes in place (collective MPI-IO); rank 0 keeps the
// XDMF. write() is collective, with the same run_dir on every rank.
#include <string>
#include <utility>
#include <vector>

#include <sqdem/gas/gas_solver.hpp>

namespace sqdem::gas {

class GasFieldWriter {
 public:
  // `earlier`: (step, time) of the snapshots a restarted run wrote before,
  // kept in fields.xmf.
  explicit GasFieldWriter(std::string run_dir, std::vector<std::pair<long, double>> earlier = {});
  // Writes one snapshot; throws std::runtime_error (on every rank) when HDF5 fails.
  void write(const GasSolver& solver, long step);
  const std::vector<std::pair<long, double>>& snapshots() const { return snapshots_; }

 private:
  std::string dir_;
  std::vector<std::pair<long, double>> snapshots_;  // (step, time)
};

}  // namespace sqdem::gas
