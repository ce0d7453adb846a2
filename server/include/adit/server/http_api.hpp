#pragma once

// The HTTP edge of adit-server (issue 13): routes of the REST API over cpp-httplib, with one
// error body everywhere, bearer-token auth, request size limits and streamed responses (live
// events, backups). Handlers are plain functions request -> response over the server's
// library; they never see httplib.

#include "adit/server/json_writer.hpp"
#include "adit/storage/records.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace adit::server {

/// An error answered with the API's error body {"code", "message", "field"}.
class ApiError : public std::runtime_error {
 public:
  /// `status`: the HTTP status; `code`: stable lower-case name ("bad_request", "not_found",
  /// ...); `field`: the request field at fault, empty when none.
  ApiError(int status, std::string code, const std::string& message, std::string field = {});
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const std::string& code() const { return code_; }
  [[nodiscard]] const std::string& field() const { return field_; }

  [[nodiscard]] static ApiError bad_request(const std::string& message, std::string field = {});
  [[nodiscard]] static ApiError not_found(const std::string& message, std::string field = {});
  [[nodiscard]] static ApiError conflict(const std::string& message, std::string field = {});
  [[nodiscard]] static ApiError unavailable(const std::string& message);

 private:
  int status_;
  std::string code_;
  std::string field_;
};

/// The ApiError of a storage outcome that is not kOk: kNotFound 404 not_found, kConflict and
/// kStaleEpoch 409 conflict, kTooLarge 413 payload_too_large; the message is `reason`.
[[noreturn]] void throw_outcome(storage::Outcome outcome, const std::string& reason,
                                std::string field = {});

/// The value of an ok Result; throws the ApiError of its outcome otherwise.
template <typename T>
T take(storage::Result<T> result, std::string field = {}) {
  if (!result.ok()) throw_outcome(result.outcome, result.reason, std::move(field));
  return std::move(result.value);
}

/// Largest page a list route returns (`?limit=`).
inline constexpr std::size_t kMaxPageLimit = 1000;

/// A request as a handler sees it. Accessors throw ApiError(400) naming the parameter.
struct ApiRequest {
  std::string method;                         ///< "GET", "POST", ...
  std::string path;                           ///< without the query
  std::map<std::string, std::string> params;  ///< path captures, by name ({id} -> "id")
  std::multimap<std::string, std::string> query;
  std::multimap<std::string, std::string> headers;  ///< names lower-case
  std::string body;                                 ///< the body (not for upload routes)
  std::filesystem::path body_file;  ///< upload routes: the body, in a file removed afterwards
  std::string actor;                ///< who asks: X-Adit-Actor, else "api"

  /// The body as a JSON document: 415 unless the content type is JSON (or absent), 400
  /// naming the byte where it is malformed.
  [[nodiscard]] nlohmann::json json_body() const;
  /// A path capture (always present on a matched route).
  [[nodiscard]] const std::string& param(const std::string& name) const;
  /// A path capture that is a positive integer id.
  [[nodiscard]] std::int64_t id_param(const std::string& name) const;
  /// A query parameter (the first when repeated); nullopt when absent.
  [[nodiscard]] std::optional<std::string> query_value(const std::string& name) const;
  /// A header by lower-case name; nullopt when absent.
  [[nodiscard]] std::optional<std::string> header(const std::string& name) const;
  /// `?name=` as a positive integer id; nullopt when absent.
  [[nodiscard]] std::optional<std::int64_t> id_query(const std::string& name) const;
  /// `?name=` as a finite number; nullopt when absent.
  [[nodiscard]] std::optional<double> number_query(const std::string& name) const;
  /// `?name=` as a time: Unix seconds or ISO 8601 UTC/offset ("2026-12-17T06:00:00Z");
  /// nullopt when absent.
  [[nodiscard]] std::optional<double> time_query(const std::string& name) const;
  /// `?name=` as a flag: absent or "0"/"false" false, ""/"1"/"true" true.
  [[nodiscard]] bool flag_query(const std::string& name) const;
  /// `?limit=` (1..kMaxPageLimit, default 100) and `?after=` (a list's `next` cursor).
  [[nodiscard]] storage::Page page() const;
};

/// What a handler answers.
struct ApiResponse {
  int status{200};
  nlohmann::json body;  ///< sent as JSON (not for 204, `text`, `file` or `stream`)
  /// When not empty: sent as the body instead of `body`, of `content_type` (JSON when that
  /// is empty: a page_json's text), e.g. an HTML page.
  std::string text;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string content_type;  ///< of `text` / `file` / `stream`
  /// Sent as the body; removed after sending when `remove_file` (e.g. a backup copy).
  std::filesystem::path file;
  bool remove_file{false};
  /// A streamed body (Server-Sent Events): called again and again on the connection's
  /// thread; appends what to send now to `out` and returns false to end the response. It
  /// must return within about a second (wait with a timeout) so that a closed connection or
  /// the server's stop is noticed.
  std::function<bool(std::string& out)> stream;

  [[nodiscard]] static ApiResponse created(nlohmann::json body);
  [[nodiscard]] static ApiResponse no_content();
};

/// A list page as JSON text: {"items": [...], "next": cursor | null}; `item` writes one
/// item (a callable (JsonWriter&, const T&)) or returns it as an nlohmann::json.
template <typename T, typename F>
std::string page_json(const storage::PageOf<T>& page, F&& item) {
  std::string out;
  out.reserve(64 + 512 * page.items.size());  // most items take less: few reallocations
  JsonWriter w(out);
  w.begin_object().key("items").begin_array();
  for (const T& x : page.items) {
    if constexpr (std::is_invocable_v<F&, JsonWriter&, const T&>) {
      item(w, x);
    } else {
      w.raw(item(x).dump());
    }
  }
  w.end_array().key("next");
  if (page.more && !page.next.empty()) {
    w.value(page.next);
  } else {
    w.null();
  }
  w.end_object();
  return out;
}

/// How a route reads its request.
struct RouteOptions {
  /// The body is streamed to a temporary file (ApiRequest::body_file), up to
  /// HttpOptions::max_upload_bytes, instead of memory (max_body_bytes).
  bool upload{false};
  /// Answered without a token (the health check).
  bool open{false};
};

/// Where and how the API listens (site.toml `[api]`).
struct HttpOptions {
  std::string bind{"127.0.0.1"};  ///< address to bind; non-loopback needs a token
  int port{8470};                 ///< 0: any free port (HttpApi::start returns it)
  std::string token;              ///< bearer token; empty: no auth (loopback only)
  std::size_t max_body_bytes{std::size_t{1} << 20};      ///< largest JSON body, bytes
  std::size_t max_upload_bytes{std::size_t{512} << 20};  ///< largest map upload, bytes
  std::size_t threads{32};  ///< connections served at once (a live stream holds one)
  std::filesystem::path upload_dir{std::filesystem::temp_directory_path()};

  /// Throws std::invalid_argument naming the field: a port outside 0..65535, zero limits or
  /// threads, and a bind address that is not loopback while no token is set.
  void validate() const;
};

/// True for 127.0.0.0/8, ::1 and "localhost".
[[nodiscard]] bool is_loopback_address(std::string_view address);

/// The HTTP server: a route table dispatched over cpp-httplib. Routes are added before
/// start(); handlers run on the server's threads (they must be thread-safe) and answer with
/// an ApiResponse or throw: ApiError as it is, std::invalid_argument as 400 bad_request
/// (the field taken from a "field: ..." message), storage::StorageError and anything else
/// as 500 internal (logged). Unknown paths answer 404, known paths with another method 405.
class HttpApi {
 public:
  using Handler = std::function<ApiResponse(const ApiRequest&)>;

  /// Throws std::invalid_argument on bad options (HttpOptions::validate).
  explicit HttpApi(HttpOptions options);
  ~HttpApi();  ///< stops
  HttpApi(const HttpApi&) = delete;
  HttpApi& operator=(const HttpApi&) = delete;

  /// Adds a route: `method` GET/POST/PUT/PATCH/DELETE, `pattern` a path whose segments are
  /// literal or "{name}" captures ("/api/v1/tasks/{id}"). Throws std::invalid_argument on
  /// a bad method or pattern, a pattern added twice for one method, or after start().
  void route(std::string_view method, std::string_view pattern, Handler handler,
             RouteOptions options = {});

  /// One route of the table.
  struct RouteInfo {
    std::string method;
    std::string pattern;
  };
  /// Every route, in the order added.
  [[nodiscard]] std::vector<RouteInfo> routes() const;

  /// Binds and serves on a thread of its own; returns the port. Throws std::runtime_error
  /// naming the address when it cannot bind.
  int start();
  /// Ends every stream, stops listening and joins; idempotent.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace adit::server
