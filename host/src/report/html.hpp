// strapcal host — text made safe inside HTML (element content and double-quoted attribute
// values): the one escape of the report room's pages.
#pragma once

#include <string>

namespace sc::report {

inline std::string html_escape(const std::string &s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace sc::report
