#pragma once
// CPU time of the calling thread: what a piece of work costs, apart from what the machine's other
// load takes away (these machines are shared, so wall time alone says little).

namespace papertrack::stats {

/// Seconds of CPU the calling thread has used (CLOCK_THREAD_CPUTIME_ID).
double thread_cpu_s();

}  // namespace papertrack::stats
