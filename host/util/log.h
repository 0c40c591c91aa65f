// host/util/log.h — one-line diagnostics on stderr ("pray: warning: ...").
// Owns: the prefix and the quiet switch.  Everything user-facing that is not
// a result goes through here, so --quiet and MPI rank prefixes apply once.
#pragma once

#include <string>

namespace pray {

void set_log_prefix(const std::string& prefix);  // e.g. "pray[rank 2]"
void set_log_quiet(bool quiet);                  // silences info, not warnings
void log_warning(const std::string& message);
void log_info(const std::string& message);
void log_error(const std::string& message);

}  // namespace pray
