#pragma once

// The `adit` command's one way to the server: HTTP requests to adit-server's REST API
// (/api/v1, JSON in and out, `Authorization: Bearer TOKEN`), with the server's error body
// turned into an ApiError that carries the exit status it means.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace httplib {
class Client;
}

namespace adit::cli_client {

/// Exit statuses of `adit` (documented in `adit --help` and server/README.md).
inline constexpr int kExitOk = 0;            ///< done
inline constexpr int kExitRefused = 1;       ///< the server refused (4xx), or a local failure
inline constexpr int kExitUsage = 2;         ///< bad command line (cli::kUsageError)
inline constexpr int kExitUnreachable = 3;   ///< no connection, or no answer within --timeout
inline constexpr int kExitUnauthorized = 4;  ///< 401: no token or a wrong one
inline constexpr int kExitServerError = 5;   ///< 5xx, or an answer that is not the API's

/// The exit status an HTTP status ends `adit` with: 2xx 0, 401 4, other 4xx 1, else 5.
int exit_status_of_http(int http_status);

/// A request the server answered with an error status; code/message/field from its error
/// body {code, message, field} (a body that is not one: code "http_<status>", the text).
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string code, std::string message, std::string field);
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const std::string& code() const { return code_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  /// The request field the error is about; empty when none.
  [[nodiscard]] const std::string& field() const { return field_; }
  [[nodiscard]] int exit_status() const { return exit_status_of_http(status_); }

 private:
  int status_;
  std::string code_;
  std::string message_;
  std::string field_;
};

/// The server could not be reached (connection refused, name unknown, timeout): exit 3.
class UnreachableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An answer that is not the API's (not JSON where JSON was due, a wrong shape): exit 5.
class BadAnswerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where the server is and how long to wait.
struct ApiOptions {
  std::string server{"http://127.0.0.1:8470"};  ///< http[s]://host[:port][/prefix]
  std::string token;                            ///< bearer token; empty: none sent
  double timeout_s{60.0};  ///< connect, and each read/write of a request, s (> 0)
};

/// Query parameters, in order (values are percent-encoded by the client).
using Query = std::vector<std::pair<std::string, std::string>>;

/// "a%2Fb": one path segment (an id) percent-encoded.
std::string path_segment(std::string_view id);

/// HTTP client of the API. Paths are given without the base ("/maps"): "/api/v1" is added.
/// Every call throws ApiError, UnreachableError or BadAnswerError as above. Not thread-safe
/// except stop(), which may be called from any thread.
class ApiClient {
 public:
  /// Throws std::invalid_argument naming `--server` when the URL is not http[s]://host[:port].
  explicit ApiClient(ApiOptions options);
  ~ApiClient();
  ApiClient(const ApiClient&) = delete;
  ApiClient& operator=(const ApiClient&) = delete;

  /// GET; the JSON answer.
  nlohmann::json get(const std::string& path, const Query& query = {});
  /// GET a page that is not JSON (e.g. the mission report); its body. Throws BadAnswerError
  /// unless the answer's content type starts with `content_type` (e.g. "text/html").
  std::string get_text(const std::string& path, std::string_view content_type);
  /// POST a JSON body; the JSON answer (null for an empty one).
  nlohmann::json post(const std::string& path, const nlohmann::json& body, const Query& query = {});
  /// DELETE; the JSON answer (null for 204).
  nlohmann::json del(const std::string& path);
  /// Every item of a list (`{items, next}`), following `next` cursors until none or `limit`
  /// items: {"items": [...], "next": cursor of the rest or null}.
  nlohmann::json get_all(const std::string& path, Query query, std::size_t limit);

  /// Called with bytes sent so far and the total while a body is uploaded.
  using UploadProgress = std::function<void(std::uint64_t sent, std::uint64_t total)>;
  /// POST the bytes of `file` (application/octet-stream), streamed; the JSON answer. Throws
  /// std::invalid_argument naming the file when it cannot be read.
  nlohmann::json upload(const std::string& path, const Query& query,
                        const std::filesystem::path& file, const UploadProgress& progress);

  /// POST with an empty body, the answer's bytes handed to `sink` as they arrive (when the
  /// status is 2xx; an error answer throws ApiError). `sink` returns false to abort (then
  /// throws std::runtime_error "aborted"). Returns the bytes received.
  std::uint64_t post_download(const std::string& path,
                              const std::function<bool(const char*, std::size_t)>& sink);

  /// GET a stream: `headers` added, `chunk` called with the bytes as they arrive (return false
  /// to stop). Returns normally when the server ends the stream or chunk returned false; an
  /// error status throws ApiError, a lost connection UnreachableError (unless stop() was
  /// called: then it returns). No read timeout while streaming beyond `idle_timeout_s`.
  void stream(const std::string& path, const Query& query,
              const std::vector<std::pair<std::string, std::string>>& headers,
              const std::function<bool(std::string_view)>& chunk, double idle_timeout_s);

  /// Aborts the request in flight (from any thread).
  void stop();

  /// The server URL as given.
  [[nodiscard]] const std::string& server() const { return options_.server; }

 private:
  [[nodiscard]] std::string target(const std::string& path, const Query& query) const;

  ApiOptions options_;
  std::string prefix_;  // path of the server URL (a reverse proxy's), without the trailing '/'
  std::unique_ptr<httplib::Client> http_;
};

}  // namespace adit::cli_client
