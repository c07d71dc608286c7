#pragma once

// How this process was started, for the files that describe a run (plan.json, report.json): the
// command line, quoted so that a shell runs it again, and the current UTC time. A program sets the
// command line once at start (the CLI's main); a library user may leave it empty.

#include <string>

namespace satstereo {

// Stores argv[0 .. argc), each argument quoted for a POSIX shell when it needs it.
void SetInvocation(int argc, const char* const* argv);
// The stored command line; empty when SetInvocation was not called.
const std::string& Invocation();
// `text` quoted for a POSIX shell: as it is when it holds only safe characters, else in single quotes.
std::string ShellQuoted(const std::string& text);
// The current UTC time as "YYYY-MM-DDThh:mm:ssZ".
std::string UtcTimeNow();
// The current time in seconds since 1970-01-01 UTC (the system clock): what a run's files record.
double UnixSecondsNow();

}  // namespace satstereo
