#pragma once
// Errors across the ranks of an MPI job (docs/ddm.md, "Errors under MPI"). An error that only
// some ranks see (a sub-model file one rank owns is missing or truncated, a read error in the
// middle of the render) must end the whole job with one line and exit code 2, never leave the
// other ranks waiting in a collective:
//  - after loading, every rank takes part in an agreement (agree_after_load): each reports
//    success or failure; if any failed, the lowest failing rank prints its one-line message,
//    and every rank throws JobError (the job then finalises MPI together and exits 2);
//  - during the render, an exception on one rank is printed by that rank and the job is
//    ended with MPI_Abort (run_or_abort): the other ranks cannot be reached any more;
//  - MpiGuard, held by the MPI session, tells whether the exception it is unwinding from was
//    agreed by every rank (then MPI_Finalize is safe) or not (then MPI_Abort, never a
//    MPI_Finalize that would wait for ranks stuck in a collective).
// The functions below are MPI's only when vitrail is built with MPI; JobError is always there.
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>

namespace vitrail::ddm {

// An error every rank of the job knows about and that was already printed (once, by one
// rank): the executable exits with exit_code() and prints nothing more.
class JobError : public std::runtime_error {
public:
    JobError(const std::string& what, int exit_code) : std::runtime_error(what), m_code(exit_code) {}
    int exit_code() const { return m_code; }

private:
    int m_code;
};

// Prints `line`, the message of an error that reached the executable's main (any but JobError,
// which was printed already), and returns the exit code, `code`. Outside mpirun, and once MPI is
// initialised (an error that reaches main then is this rank's own: the others were agreed or
// aborted), the line is printed. Under mpirun before MPI is initialised (the MPI session starts
// in ddm::render_domains) an error may be every rank's (the same command line, the same files)
// or one rank's (a file missing on its node):
//  - `render` (render_command): the start-up agreement. This rank initialises MPI and joins
//    the agreement every rank's MPI session makes first (agree_on_start): the lowest failing
//    rank prints its line, every rank exits with that rank's code. If the other ranks do not
//    come (they failed otherwise, or ended), after 60 s this rank prints its line and aborts;
//  - any other command (no MPI session to meet): rank 0 alone prints it.
int report_error(const std::string& line, int code, bool render_command);

namespace detail {

// The line the executable prints for an exception ("vitrail: error: ..." for InputError, exit
// code 2; "vitrail: internal error: ..." otherwise, exit code 1), without the newline.
std::string error_line(const std::exception_ptr& e, int* exit_code);

#ifdef VITRAIL_HAVE_MPI
// Runs `step` on every rank (a collective: every rank of MPI_COMM_WORLD must call it at the
// same point). If it threw on any rank: the lowest such rank prints its message, every rank
// throws JobError with that rank's exit code (2 for an input error). Interrupted (a signal)
// is agreed the same way, as the signal's exit code.
void agree_after_load(const std::function<void()>& step);
// Runs `step`; an exception that was not agreed by every rank (anything but JobError and an
// agreed stop, see throw_agreed) is printed by this rank, then the job ends with MPI_Abort
// (exit code 2 for an input error, 1 otherwise). Does not return in that case.
void run_or_abort(const std::function<void()>& step);
// Throws `e` marked as agreed: every rank throws it at the same point (MpiGuard then lets
// MPI_Finalize run).
[[noreturn]] void throw_agreed(std::exception_ptr e);
// Every rank saw the stop flag in the same exchange: throws core::Interrupted, agreed.
[[noreturn]] void throw_agreed_stop();

// The start-up agreement (report_error): called by the MPI session right after it initialised
// MPI, before any other MPI call. Returns when no rank failed before MPI; otherwise finalises
// MPI and throws JobError (agreed) with the failing rank's exit code.
void agree_on_start();

// Held by the MPI session for its lifetime: on destruction, whether MPI may be finalised.
class MpiGuard {
public:
    MpiGuard();
    // True when the session is being destroyed by an exception no other rank agreed on: the
    // caller must MPI_Abort instead of MPI_Finalize (prints a line saying so).
    bool must_abort() const;

private:
    int m_uncaught;
};
#endif

}  // namespace detail
}  // namespace vitrail::ddm
