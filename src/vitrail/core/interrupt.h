#pragma once
// Interruption of long renders (SIGINT, SIGTERM). The first signal only raises a flag: the
// render drivers poll interrupt_requested() between batches, finish the batch in flight and
// return what was computed (the CLI then writes the image so far and exits 128 + signal).
// A second signal ends the process at once.
namespace vitrail::core {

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

}  // namespace vitrail::core
