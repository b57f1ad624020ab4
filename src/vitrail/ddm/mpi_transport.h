#pragma once
// The MPI side of the domain decomposition (docs/ddm.md): every MPI call of vitrail is in
// mpi_transport.cpp. MPI is initialised only when the process was started by mpirun (Open
// MPI sets OMPI_COMM_WORLD_SIZE), so the plain executable never touches MPI.

namespace vitrail::ddm {

// Ranks of the job this process was launched in (1 when not under mpirun). A render under
// mpirun is render::render over a ddm::DomainBackend on every rank (ddm/domain_backend.h).
int launched_ranks();

}  // namespace vitrail::ddm
