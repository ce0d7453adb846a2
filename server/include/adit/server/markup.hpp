#pragma once

// Text put into the HTML pages and SVG figures the server and its tools write.

#include <string>
#include <string_view>

namespace adit::server {

/// `text` safe as HTML/SVG text and attribute values: & < > " ' as character references, NUL
/// dropped; other bytes (UTF-8) as they are. Thread-safe.
[[nodiscard]] std::string markup_escape(std::string_view text);

}  // namespace adit::server
