#include "adit/server/http_api.hpp"

#include "adit/server/json_reader.hpp"
#include "adit/storage/sqlite_store.hpp"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <arpa/inet.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <random>
#include <thread>

namespace adit::server {

using nlohmann::json;

// ---- errors -------------------------------------------------------------------------------

ApiError::ApiError(int status, std::string code, const std::string& message, std::string field)
    : std::runtime_error(message),
      status_(status),
      code_(std::move(code)),
      field_(std::move(field)) {}

ApiError ApiError::bad_request(const std::string& message, std::string field) {
  return {400, "bad_request", message, std::move(field)};
}
ApiError ApiError::not_found(const std::string& message, std::string field) {
  return {404, "not_found", message, std::move(field)};
}
ApiError ApiError::conflict(const std::string& message, std::string field) {
  return {409, "conflict", message, std::move(field)};
}
ApiError ApiError::unavailable(const std::string& message) { return {503, "unavailable", message}; }

void throw_outcome(storage::Outcome outcome, const std::string& reason, std::string field) {
  switch (outcome) {
    case storage::Outcome::kNotFound: throw ApiError::not_found(reason, std::move(field));
    case storage::Outcome::kConflict:
    case storage::Outcome::kStaleEpoch: throw ApiError::conflict(reason, std::move(field));
    case storage::Outcome::kTooLarge:
      throw ApiError(413, "payload_too_large", reason, std::move(field));
    case storage::Outcome::kOk: break;
  }
  throw ApiError(500, "internal", "an ok outcome was taken for an error: " + reason);
}

namespace {

json error_body(const std::string& code, const std::string& message, const std::string& field) {
  return {
      {"code", code}, {"message", message}, {"field", field.empty() ? json(nullptr) : json(field)}};
}

// "roi[2]" from a JSON path "$.roi[2]"; "" for the document itself.
std::string field_of_path(const std::string& path) {
  if (path == "$") return "";
  return path.rfind("$.", 0) == 0 ? path.substr(2) : path;
}

// The field a std::invalid_argument message names in front ("limits.radius: ..."), if any.
std::string field_of_message(const std::string& message) {
  const auto colon = message.find(':');
  if (colon == std::string::npos || colon == 0) return "";
  for (std::size_t i = 0; i < colon; ++i) {
    const char c = message[i];
    if (!(std::islower(static_cast<unsigned char>(c)) ||
          std::isdigit(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '[' ||
          c == ']')) {
      return "";
    }
  }
  const std::string field = message.substr(0, colon);
  // The store names a page's members "page.after", "page.limit": the API's are the query's.
  return field.rfind("page.", 0) == 0 ? field.substr(5) : field;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0U : 1U;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '/') {
      ++i;
      continue;
    }
    const std::size_t j = std::min(path.find('/', i), path.size());
    out.emplace_back(path.substr(i, j - i));
    i = j;
  }
  return out;
}

// Seconds since the epoch of an ISO 8601 time: YYYY-MM-DD[THH:MM[:SS[.fff]]][Z|+HH:MM|-HH:MM].
std::optional<double> parse_iso8601(const std::string& s) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double sec = 0.0;
  std::size_t pos = 0;
  const auto digits = [&](std::size_t n, int& out) {
    if (pos + n > s.size()) return false;
    int v = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const char c = s[pos + k];
      if (c < '0' || c > '9') return false;
      v = v * 10 + (c - '0');
    }
    out = v;
    pos += n;
    return true;
  };
  const auto expect = [&](char c) {
    if (pos < s.size() && s[pos] == c) {
      ++pos;
      return true;
    }
    return false;
  };
  if (!digits(4, y) || !expect('-') || !digits(2, mo) || !expect('-') || !digits(2, d)) {
    return std::nullopt;
  }
  if (pos < s.size() && (s[pos] == 'T' || s[pos] == ' ')) {
    ++pos;
    if (!digits(2, h) || !expect(':') || !digits(2, mi)) return std::nullopt;
    if (expect(':')) {
      int whole = 0;
      if (!digits(2, whole)) return std::nullopt;
      sec = whole;
      if (expect('.')) {
        double scale = 0.1;
        const std::size_t start = pos;
        while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9') {
          sec += (s[pos] - '0') * scale;
          scale /= 10.0;
          ++pos;
        }
        if (pos == start) return std::nullopt;
      }
    }
  }
  int offset_min = 0;
  if (expect('Z')) {
  } else if (pos < s.size() && (s[pos] == '+' || s[pos] == '-')) {
    const int sign = s[pos] == '-' ? -1 : 1;
    ++pos;
    int oh = 0, om = 0;
    if (!digits(2, oh)) return std::nullopt;
    expect(':');
    if (!digits(2, om)) return std::nullopt;
    offset_min = sign * (oh * 60 + om);
  }
  if (pos != s.size()) return std::nullopt;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || sec >= 61.0) return std::nullopt;
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  const std::time_t t = timegm(&tm);
  return static_cast<double>(t) + sec - offset_min * 60.0;
}

std::optional<double> parse_number(const std::string& s) {
  double v = 0.0;
  const char* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

// ---- ApiRequest ---------------------------------------------------------------------------

json ApiRequest::json_body() const {
  if (const auto type = header("content-type")) {
    const std::string t = lower(*type);
    if (t.rfind("application/json", 0) != 0) {
      throw ApiError(415, "unsupported_media_type",
                     "Content-Type '" + *type + "' is not accepted here; send application/json",
                     "Content-Type");
    }
  }
  if (body.empty()) throw ApiError::bad_request("the request needs a JSON body", "body");
  try {
    return JsonReader("").parse(body);
  } catch (const JsonFieldError& e) {
    throw ApiError::bad_request(std::string("body: ") + e.what(), "body");
  }
}

const std::string& ApiRequest::param(const std::string& name) const {
  const auto it = params.find(name);
  if (it == params.end()) throw ApiError(500, "internal", "route has no capture '" + name + "'");
  return it->second;
}

std::int64_t ApiRequest::id_param(const std::string& name) const {
  const std::string& text = param(name);
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || v < 1) {
    throw ApiError::bad_request(name + ": '" + text + "' is not an id; expected a positive integer",
                                name);
  }
  return v;
}

std::optional<std::string> ApiRequest::query_value(const std::string& name) const {
  const auto it = query.find(name);
  if (it == query.end()) return std::nullopt;
  return it->second;
}

std::optional<std::string> ApiRequest::header(const std::string& name) const {
  const auto it = headers.find(name);
  if (it == headers.end()) return std::nullopt;
  return it->second;
}

std::optional<std::int64_t> ApiRequest::id_query(const std::string& name) const {
  const auto text = query_value(name);
  if (!text) return std::nullopt;
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (ec != std::errc() || p != text->data() + text->size() || v < 1) {
    throw ApiError::bad_request(
        name + ": '" + *text + "' is not an id; expected a positive integer", name);
  }
  return v;
}

std::optional<double> ApiRequest::number_query(const std::string& name) const {
  const auto text = query_value(name);
  if (!text) return std::nullopt;
  const auto v = parse_number(*text);
  if (!v) {
    throw ApiError::bad_request(name + ": '" + *text + "' is not a finite number", name);
  }
  return v;
}

std::optional<double> ApiRequest::time_query(const std::string& name) const {
  const auto text = query_value(name);
  if (!text) return std::nullopt;
  if (auto v = parse_number(*text)) return v;
  if (auto v = parse_iso8601(*text)) return v;
  throw ApiError::bad_request(name + ": '" + *text +
                                  "' is not a time; expected Unix seconds or ISO 8601 "
                                  "(2026-12-17T06:00:00Z)",
                              name);
}

bool ApiRequest::flag_query(const std::string& name) const {
  const auto text = query_value(name);
  if (!text) return false;
  if (text->empty() || *text == "1" || *text == "true") return true;
  if (*text == "0" || *text == "false") return false;
  throw ApiError::bad_request(
      name + ": '" + *text + "' is not a flag; expected 1, 0, true or false", name);
}

storage::Page ApiRequest::page() const {
  storage::Page page;
  if (const auto text = query_value("limit")) {
    std::size_t v = 0;
    const auto [p, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
    if (ec != std::errc() || p != text->data() + text->size() || v < 1 || v > kMaxPageLimit) {
      throw ApiError::bad_request(
          "limit: '" + *text + "' is not accepted; expected 1.." + std::to_string(kMaxPageLimit),
          "limit");
    }
    page.limit = v;
  }
  if (const auto after = query_value("after")) {
    const bool printable = std::all_of(after->begin(), after->end(), [](unsigned char c) {
      return std::isalnum(c) || c == '_' || c == '.' || c == '~' || c == '-';
    });
    if (after->empty() || after->size() > 512 || !printable) {
      throw ApiError::bad_request("after: '" + after->substr(0, 64) +
                                      "' is not a cursor; pass the `next` of the page before",
                                  "after");
    }
    page.after = *after;
  }
  return page;
}

ApiResponse ApiResponse::created(json body) {
  ApiResponse r;
  r.status = 201;
  r.body = std::move(body);
  return r;
}

ApiResponse ApiResponse::no_content() {
  ApiResponse r;
  r.status = 204;
  return r;
}

// ---- options ------------------------------------------------------------------------------

bool is_loopback_address(std::string_view address) {
  if (address == "localhost" || address == "::1") return true;
  in_addr a{};
  const std::string s(address);
  if (inet_pton(AF_INET, s.c_str(), &a) != 1) return false;
  return (ntohl(a.s_addr) >> 24) == 127;
}

void HttpOptions::validate() const {
  if (port < 0 || port > 65535) {
    throw std::invalid_argument("api.port: " + std::to_string(port) +
                                " is not a port; expected 0..65535");
  }
  if (bind.empty()) throw std::invalid_argument("api.bind: must not be empty");
  if (!is_loopback_address(bind) && token.empty()) {
    throw std::invalid_argument("api.bind: " + bind +
                                " is not a loopback address; set api.token (or api.token_env) to "
                                "serve beyond this machine");
  }
  if (max_body_bytes == 0) throw std::invalid_argument("api.max_body_bytes: must be > 0");
  if (max_upload_bytes == 0) throw std::invalid_argument("api.max_upload_bytes: must be > 0");
  if (threads == 0) throw std::invalid_argument("api.threads: must be > 0");
}

// ---- HttpApi ------------------------------------------------------------------------------

struct HttpApi::Impl {
  struct Route {
    std::string method;
    std::string pattern;
    std::vector<std::string> segments;  // "{name}" captures
    Handler handler;
    RouteOptions options;
  };

  explicit Impl(HttpOptions o) : options(std::move(o)) {}

  HttpOptions options;
  std::vector<Route> table;
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> stopping{false};
  std::atomic<bool> listen_ended{false};
  std::atomic<std::size_t> streams{0};
  bool started{false};
  std::mt19937_64 names{std::random_device{}()};
  std::mutex names_mutex;

  // The route for a path, its captures, and whether another method has it (405).
  const Route* match(const std::string& method, const std::string& path,
                     std::map<std::string, std::string>& params,
                     std::vector<std::string>& allowed) const {
    const std::vector<std::string> parts = split_path(path);
    const Route* found = nullptr;
    for (const Route& r : table) {
      if (r.segments.size() != parts.size()) continue;
      std::map<std::string, std::string> captures;
      bool ok = true;
      for (std::size_t i = 0; i < parts.size() && ok; ++i) {
        const std::string& s = r.segments[i];
        if (s.size() > 2 && s.front() == '{' && s.back() == '}') {
          captures[s.substr(1, s.size() - 2)] = parts[i];
        } else {
          ok = s == parts[i];
        }
      }
      if (!ok) continue;
      if (r.method == method && !found) {
        found = &r;
        params = std::move(captures);
      } else {
        allowed.push_back(r.method);
      }
    }
    return found;
  }

  std::filesystem::path temp_file() {
    std::lock_guard lock(names_mutex);
    char name[40];
    std::snprintf(name, sizeof name, "adit-upload-%016llx",
                  static_cast<unsigned long long>(names()));
    return options.upload_dir / name;
  }

  void send_error(httplib::Response& res, int status, const std::string& code,
                  const std::string& message, const std::string& field) const {
    res.status = status;
    res.set_content(error_body(code, message, field).dump(), "application/json; charset=utf-8");
  }

  void serve(const httplib::Request& req, httplib::Response& res,
             const httplib::ContentReader* reader) {
    const auto started_at = std::chrono::steady_clock::now();
    ApiRequest request;
    request.method = req.method;
    request.path = req.path;
    for (const auto& [k, v] : req.params) request.query.emplace(k, v);
    for (const auto& [k, v] : req.headers) request.headers.emplace(lower(k), v);
    std::filesystem::path upload;
    try {
      std::vector<std::string> allowed;
      const Route* route = match(req.method, req.path, request.params, allowed);
      if (!route) {
        if (!allowed.empty()) {
          std::string allow;
          for (const std::string& m : allowed) allow += (allow.empty() ? "" : ", ") + m;
          res.set_header("Allow", allow);
          throw ApiError(405, "method_not_allowed",
                         req.method + " is not served on " + req.path + "; allowed: " + allow);
        }
        throw ApiError::not_found("no route " + req.method + " " + req.path +
                                  " (the API is described in server/openapi.yaml)");
      }
      if (!route->options.open && !options.token.empty()) {
        const auto auth = request.header("authorization");
        const std::string prefix = "Bearer ";
        if (!auth || auth->rfind(prefix, 0) != 0 ||
            !constant_time_equal(auth->substr(prefix.size()), options.token)) {
          res.set_header("WWW-Authenticate", "Bearer");
          throw ApiError(401, "unauthorized",
                         auth ? "the bearer token is not accepted"
                              : "this server needs 'Authorization: Bearer <token>'",
                         "Authorization");
        }
      }
      request.actor = "api";
      if (const auto actor = request.header("x-adit-actor")) {
        const bool printable = !actor->empty() && actor->size() <= 64 &&
                               std::all_of(actor->begin(), actor->end(),
                                           [](unsigned char c) { return c >= 0x21 && c < 0x7f; });
        if (!printable) {
          throw ApiError::bad_request(
              "X-Adit-Actor: expected 1..64 printable characters without spaces", "X-Adit-Actor");
        }
        request.actor = *actor;
      }
      read_body(req, *route, reader, request, upload);
      ApiResponse response = route->handler(request);
      write(res, std::move(response));
    } catch (const ApiError& e) {
      send_error(res, e.status(), e.code(), e.what(), e.field());
    } catch (const JsonFieldError& e) {
      send_error(res, 400, "bad_request", e.what(), field_of_path(e.path()));
    } catch (const std::invalid_argument& e) {
      send_error(res, 400, "bad_request", e.what(), field_of_message(e.what()));
    } catch (const storage::StorageError& e) {
      spdlog::error("api {} {}: database: {}", req.method, req.path, e.what());
      send_error(res, 500, "internal", std::string("database: ") + e.what(), "");
    } catch (const std::exception& e) {
      spdlog::error("api {} {}: {}", req.method, req.path, e.what());
      send_error(res, 500, "internal", e.what(), "");
    }
    if (!upload.empty()) {
      std::error_code ec;
      std::filesystem::remove(upload, ec);
    }
    spdlog::debug(
        "api {} {} -> {} ({:.1f} ms)", req.method, req.path, res.status,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_at)
            .count());
  }

  void read_body(const httplib::Request& req, const Route& route,
                 const httplib::ContentReader* reader, ApiRequest& request,
                 std::filesystem::path& upload) {
    const std::size_t limit =
        route.options.upload ? options.max_upload_bytes : options.max_body_bytes;
    const auto too_large = [&] {
      return ApiError(
          413, "payload_too_large",
          "the body is larger than " + std::to_string(limit) + " bytes accepted here" +
              (route.options.upload ? " (api.max_upload_bytes)" : " (api.max_body_bytes)"),
          "body");
    };
    if (req.has_header("Content-Length")) {
      const std::string n = req.get_header_value("Content-Length");
      std::size_t length = 0;
      const auto [p, ec] = std::from_chars(n.data(), n.data() + n.size(), length);
      if (ec == std::errc() && length > limit) throw too_large();
    }
    if (reader == nullptr) {  // GET: httplib read whatever came
      if (req.body.size() > limit) throw too_large();
      request.body = req.body;
      return;
    }
    std::size_t size = 0;
    bool over = false;
    if (route.options.upload) {
      upload = temp_file();
      std::ofstream out(upload, std::ios::binary);
      if (!out) throw std::runtime_error("cannot write the upload to " + upload.string());
      const bool ok = (*reader)([&](const char* data, std::size_t n) {
        size += n;
        if (size > limit) {
          over = true;
          return false;
        }
        out.write(data, static_cast<std::streamsize>(n));
        return static_cast<bool>(out);
      });
      out.close();
      if (over) throw too_large();
      if (!ok || !out) throw ApiError::bad_request("the body could not be read whole", "body");
      request.body_file = upload;
      return;
    }
    const bool ok = (*reader)([&](const char* data, std::size_t n) {
      size += n;
      if (size > limit) {
        over = true;
        return false;
      }
      request.body.append(data, n);
      return true;
    });
    if (over) throw too_large();
    if (!ok) throw ApiError::bad_request("the body could not be read whole", "body");
  }

  void write(httplib::Response& res, ApiResponse response) {
    res.status = response.status;
    for (const auto& [k, v] : response.headers) res.set_header(k, v);
    if (response.stream) {
      streams.fetch_add(1);
      auto stream = std::make_shared<std::function<bool(std::string&)>>(std::move(response.stream));
      res.set_chunked_content_provider(
          response.content_type.empty() ? "text/event-stream" : response.content_type,
          [this, stream](std::size_t, httplib::DataSink& sink) {
            if (stopping.load()) {
              sink.done();
              return true;
            }
            std::string out;
            const bool more = (*stream)(out);
            if (!out.empty() && !sink.write(out.data(), out.size())) return false;
            if (!more || stopping.load()) sink.done();
            return true;
          },
          [this](bool) { streams.fetch_sub(1); });
      return;
    }
    if (!response.file.empty()) {
      const std::filesystem::path file = response.file;
      const bool remove = response.remove_file;
      std::error_code ec;
      const auto size = std::filesystem::file_size(file, ec);
      if (ec) {
        throw std::runtime_error("cannot send " + file.string() + ": " + ec.message());
      }
      auto in = std::make_shared<std::ifstream>(file, std::ios::binary);
      res.set_content_provider(
          static_cast<std::size_t>(size),
          response.content_type.empty() ? "application/octet-stream" : response.content_type,
          [in](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
            std::vector<char> buf(std::min<std::size_t>(length, 1 << 20));
            in->seekg(static_cast<std::streamoff>(offset));
            in->read(buf.data(), static_cast<std::streamsize>(buf.size()));
            const auto got = static_cast<std::size_t>(in->gcount());
            return got > 0 && sink.write(buf.data(), got);
          },
          [file, remove](bool) {
            if (remove) {
              std::error_code e;
              std::filesystem::remove(file, e);
            }
          });
      return;
    }
    if (response.status == 204) return;
    if (!response.text.empty()) {
      res.set_content(std::move(response.text), response.content_type.empty()
                                                    ? "application/json; charset=utf-8"
                                                    : response.content_type);
      return;
    }
    res.set_content(response.body.dump(), "application/json; charset=utf-8");
  }
};

HttpApi::HttpApi(HttpOptions options) {
  options.validate();
  impl_ = std::make_unique<Impl>(std::move(options));
}

HttpApi::~HttpApi() { stop(); }

void HttpApi::route(std::string_view method, std::string_view pattern, Handler handler,
                    RouteOptions options) {
  static const std::vector<std::string> kMethods{"GET", "POST", "PUT", "PATCH", "DELETE"};
  const std::string m(method);
  if (std::find(kMethods.begin(), kMethods.end(), m) == kMethods.end()) {
    throw std::invalid_argument("route method '" + m + "' is not one of GET POST PUT PATCH DELETE");
  }
  if (impl_->started) throw std::invalid_argument("routes are added before start()");
  if (pattern.empty() || pattern.front() != '/') {
    throw std::invalid_argument("route pattern '" + std::string(pattern) + "' must start with /");
  }
  for (const Impl::Route& r : impl_->table) {
    if (r.method == m && r.pattern == pattern) {
      throw std::invalid_argument("route " + m + " " + std::string(pattern) + " added twice");
    }
  }
  impl_->table.push_back(
      {m, std::string(pattern), split_path(pattern), std::move(handler), options});
}

std::vector<HttpApi::RouteInfo> HttpApi::routes() const {
  std::vector<RouteInfo> out;
  for (const Impl::Route& r : impl_->table) out.push_back({r.method, r.pattern});
  return out;
}

int HttpApi::start() {
  Impl& i = *impl_;
  if (i.started) throw std::invalid_argument("HttpApi::start called twice");
  i.started = true;
  httplib::Server& s = i.server;
  const std::size_t threads = i.options.threads;
  s.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // Larger bodies are refused by each route as it reads them (413 with the error body).
  s.set_payload_max_length(std::max(i.options.max_upload_bytes, i.options.max_body_bytes));
  s.set_keep_alive_timeout(5);
  // httplib closes a connection after 5 requests by default: a busy client then reconnects
  // every fifth request, and a burst of reconnects overflows the library's listen backlog
  // (5), where a dropped connection attempt is retried only after a second. A connection
  // still ends after 5 s idle, so waiting connections get a thread.
  s.set_keep_alive_max_count(1000);
  // A response goes out as two writes (headers, then body): with Nagle's algorithm the body's
  // last segment waits for the client's delayed ACK of the headers, ~40 ms on Linux.
  s.set_tcp_nodelay(true);
  // httplib's default sets SO_REUSEPORT, with which a second server on the same port would
  // bind too and share its connections; SO_REUSEADDR only lets a restart take the port at
  // once. A send buffer that holds a whole page (1 MiB; accepted sockets inherit it) writes it
  // in one go instead of waking the thread each time the client has read a piece.
  s.set_socket_options([](socket_t sock) {
    const int yes = 1;
    const int send_buffer = 1 << 20;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    ::setsockopt(sock, SOL_SOCKET, SO_SNDBUF, &send_buffer, sizeof send_buffer);
  });
  const auto plain = [&i](const httplib::Request& req, httplib::Response& res) {
    i.serve(req, res, nullptr);
  };
  const auto with_body = [&i](const httplib::Request& req, httplib::Response& res,
                              const httplib::ContentReader& reader) { i.serve(req, res, &reader); };
  s.Get(".*", plain);
  s.Post(".*", with_body);
  s.Put(".*", with_body);
  s.Patch(".*", with_body);
  s.Delete(".*", with_body);
  // What httplib answers itself (a malformed request line, a body over the payload limit).
  s.set_error_handler([&i](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string code = res.status == 413   ? "payload_too_large"
                             : res.status == 404 ? "not_found"
                             : res.status >= 500 ? "internal"
                                                 : "bad_request";
    i.send_error(res, res.status, code,
                 res.status == 413
                     ? "the request is larger than this server accepts"
                     : "the request could not be served (HTTP " + std::to_string(res.status) + ")",
                 "");
  });
  const int port = i.options.port == 0
                       ? s.bind_to_any_port(i.options.bind)
                       : (s.bind_to_port(i.options.bind, i.options.port) ? i.options.port : -1);
  if (port < 0) {
    throw std::runtime_error("cannot listen on " + i.options.bind + ":" +
                             std::to_string(i.options.port) +
                             " (in use, or not an address of this machine)");
  }
  i.listen_ended = false;
  i.thread = std::thread([&i] {
    i.server.listen_after_bind();
    i.listen_ended = true;
  });
  // httplib's stop() does nothing before the accept loop runs: wait for it, so that a stop()
  // right after start() is not lost (the loop starts within microseconds).
  while (!s.is_running() && !i.listen_ended) std::this_thread::yield();
  return port;
}

void HttpApi::stop() {
  if (!impl_ || !impl_->started) return;
  impl_->stopping.store(true);
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace adit::server
