// Errors across the ranks of an MPI job (mpi_errors.h, docs/ddm.md "Errors under MPI").
#include "vitrail/ddm/mpi_errors.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <string_view>
#include <thread>

#include "vitrail/core/error.h"
#include "vitrail/core/interrupt.h"
#include "vitrail/ddm/mpi_transport.h"

#ifdef VITRAIL_HAVE_MPI
#include <mpi.h>
#endif

namespace vitrail::ddm::detail {

std::string error_line(const std::exception_ptr& e, int* exit_code) {
    try {
        std::rethrow_exception(e);
    } catch (const JobError& x) {
        *exit_code = x.exit_code();
        return x.what();
    } catch (const InputError& x) {
        *exit_code = kExitBadInput;
        return std::string("vitrail: error: ") + x.what();
    } catch (const core::Interrupted& x) {
        *exit_code = x.exit_code();
        return std::string("vitrail: ") + x.what();
    } catch (const std::exception& x) {
        *exit_code = kExitBug;
        return std::string("vitrail: internal error: ") + x.what();
    } catch (...) {
        *exit_code = kExitBug;
        return "vitrail: internal error: unknown exception";
    }
}

#ifdef VITRAIL_HAVE_MPI

namespace {

// Set just before every rank throws the same exception at the same point (the main thread
// makes every MPI call, MPI_THREAD_FUNNELED).
std::atomic<bool> g_agreed{false};

void print_line(const std::string& line) {
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
}

}  // namespace

void throw_agreed(std::exception_ptr e) {
    g_agreed = true;
    std::rethrow_exception(e);
}

void throw_agreed_stop() {
    const int sig = core::interrupt_signal();
    int code = 0;
    const std::string line = error_line(std::make_exception_ptr(core::Interrupted(sig > 0 ? sig : SIGTERM)), &code);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) print_line(line);  // once for the job
    throw_agreed(std::make_exception_ptr(JobError(line, code)));
}

void agree_after_load(const std::function<void()>& step) {
    std::exception_ptr error;
    try {
        step();
    } catch (...) {
        error = std::current_exception();
    }
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    // The lowest failing rank (ranks: none failed).
    int mine = error ? rank : ranks, first = ranks;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (first == ranks) return;
    int code = kExitBadInput;
    std::string line = "vitrail: rank " + std::to_string(first) + " failed";
    if (rank == first) {
        line = error_line(error, &code);
        print_line(line);
    }
    MPI_Bcast(&code, 1, MPI_INT, first, MPI_COMM_WORLD);
    throw_agreed(std::make_exception_ptr(JobError(line, code)));
}

namespace {

// The start-up agreement's collective (MPI_COMM_WORLD, non-blocking on both sides: a
// non-blocking collective matches only non-blocking ones): the lowest rank that failed before
// MPI (ranks: none), then that rank's exit code. false: not every rank came within timeout_s.
bool start_agreement(bool failed, int* code, int* first, double timeout_s) {
    int rank = 0, ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    int mine = failed ? rank : ranks;
    *first = ranks;
    MPI_Request req = MPI_REQUEST_NULL;
    MPI_Iallreduce(&mine, first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD, &req);
    const auto t0 = std::chrono::steady_clock::now();
    for (int done = 0;;) {
        MPI_Test(&req, &done, MPI_STATUS_IGNORE);
        if (done) break;
        if (timeout_s > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s)
            return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (*first == ranks) return true;
    MPI_Ibcast(code, 1, MPI_INT, *first, MPI_COMM_WORLD, &req);
    MPI_Wait(&req, MPI_STATUS_IGNORE);
    return true;
}

}  // namespace

void agree_on_start() {
    int code = kExitBadInput, first = 0;
    start_agreement(false, &code, &first, 0);
    int ranks = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    if (first == ranks) return;
    MPI_Finalize();
    throw_agreed(std::make_exception_ptr(JobError("vitrail: rank " + std::to_string(first) + " failed", code)));
}

void run_or_abort(const std::function<void()>& step) {
    try {
        step();
    } catch (...) {
        if (g_agreed) throw;
        int code = kExitBug;
        print_line(error_line(std::current_exception(), &code));
        // The other ranks may be waiting in a collective this rank will never enter: end them.
        MPI_Abort(MPI_COMM_WORLD, code);
        std::_Exit(code);
    }
}

MpiGuard::MpiGuard() : m_uncaught(std::uncaught_exceptions()) {}

bool MpiGuard::must_abort() const {
    if (std::uncaught_exceptions() <= m_uncaught || g_agreed) return false;
    print_line(
        "vitrail: internal error: a rank left the render on an error the other ranks do not know; ending the job");
    return true;
}

#endif

}  // namespace vitrail::ddm::detail

namespace vitrail::ddm {

int report_error(const std::string& line, int code, bool render_command) {
    int initialised = 0;
#ifdef VITRAIL_HAVE_MPI
    MPI_Initialized(&initialised);  // allowed before MPI_Init, and true after MPI_Finalize
#endif
    if (launched_ranks() <= 1 || initialised) {
        std::fprintf(stderr, "%s\n", line.c_str());
        return code;
    }
#ifdef VITRAIL_HAVE_MPI
    if (render_command) {
        int provided = 0, first = 0, rank = 0, agreed = code;
        MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
        MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_ARE_FATAL);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        if (!detail::start_agreement(true, &agreed, &first, 60.0)) {
            std::fprintf(stderr, "%s\n", line.c_str());
            std::fflush(stderr);
            MPI_Abort(MPI_COMM_WORLD, code);
            return code;
        }
        if (rank == first) std::fprintf(stderr, "%s\n", line.c_str());
        std::fflush(stderr);
        MPI_Finalize();
        return agreed;
    }
#endif
    // Another command under mpirun: every rank parsed the same command line.
    const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
    if (!rank || std::string_view(rank) == "0") std::fprintf(stderr, "%s\n", line.c_str());
    return code;
}

}  // namespace vitrail::ddm
