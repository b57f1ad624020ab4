#pragma once
// Interruption of long renders (SIGINT, SIGTERM). The first signal only raises a flag: the
// render drivers poll interrupt_requested() between batches, finish the batch in flight and
// return what was computed (the CLI then writes the image so far and exits 128 + signal).
// A second signal (0.5 s or more after the first) ends the process at once.
#include <stdexcept>
#include <string>

namespace vitrail::core {

// Thrown by a render driver that stopped on interrupt_requested() without an image to return;
// the executable prints one line and exits 128 + signal().
class Interrupted : public std::runtime_error {
public:
    explicit Interrupted(int signal_number)
        : std::runtime_error("interrupted by signal " + std::to_string(signal_number)), m_signal(signal_number) {}
    int signal() const { return m_signal; }
    int exit_code() const { return 128 + m_signal; }

private:
    int m_signal;
};

// Installs the handlers (idempotent). Only the executable calls it; a library user who does
// not call it never sees interrupt_requested() become true unless request_interrupt is called.
void install_interrupt_handlers();
// Whether a stop was asked for (async-signal-safe to set, cheap to poll: one relaxed load).
bool interrupt_requested();
// The signal that asked (0: none).
int interrupt_signal();
// Asks for a stop as a signal would (tests; an MPI rank relaying another rank's stop).
void request_interrupt(int signal_number);
// Clears the flag (tests).
void clear_interrupt();
// Throws Interrupted for the signal that asked (SIGTERM when request_interrupt was not given one).
[[noreturn]] void throw_interrupted();

}  // namespace vitrail::core
