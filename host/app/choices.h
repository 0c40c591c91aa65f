// host/app/choices.h — options whose value is one of a few names.
// Owns: the {name, value, help} table type and what is read from a table:
// parsing with a one-line error, the name of a value (config_json, the
// summary line) and the help text of the CLI.  Each option has exactly one
// table (render_options.cpp), the one place that knows its choices, the way
// IceT's select.c is the one place that knows its strategies.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "util/error.h"

namespace pray {

template <class Value>
struct Choice {
  const char* name;
  Value value;
  const char* help;  // one short phrase
};

template <class Value, size_t N>
struct ChoiceTable {
  const char* option;  // "--assign"
  Choice<Value> choices[N];

  // "makespan | random"
  std::string names() const {
    std::string s;
    for (const auto& c : choices) s += (s.empty() ? "" : " | ") + std::string(c.name);
    return s;
  }
  // "makespan (LPT over all devices) | random (...)"
  std::string help() const {
    std::string s;
    for (const auto& c : choices)
      s += (s.empty() ? "" : " | ") + std::string(c.name) + " (" + c.help + ")";
    return s;
  }
  // Throws InputError "--assign: 'x' is not makespan or random".
  Value parse(std::string_view text) const {
    for (const auto& c : choices)
      if (text == c.name) return c.value;
    std::string list;
    for (size_t i = 0; i < N; ++i)
      list += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + choices[i].name;
    throw InputError(std::string(option) + ": '" + std::string(text) + "' is not " + list);
  }
  const char* name(Value v) const {
    for (const auto& c : choices)
      if (c.value == v) return c.name;
    return "?";
  }
};

}  // namespace pray
