#include "adit/cli_client/api_client.hpp"

#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>

namespace adit::cli_client {

using nlohmann::json;

namespace {

constexpr const char* kBase = "/api/v1";

bool unreserved(unsigned char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '_' || c == '.' || c == '~';
}

std::string percent_encode(std::string_view s, std::string_view keep = "") {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (unreserved(c) || keep.find(ch) != std::string_view::npos) {
      out += ch;
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 0xF];
    }
  }
  return out;
}

// The error body {code, message, field} of an answer, or one made from its status and text.
ApiError error_of(int status, const std::string& body) {
  try {
    const json j = json::parse(body);
    if (j.is_object() && j.contains("code") && j["code"].is_string()) {
      const auto text = [&](const char* key) {
        const auto it = j.find(key);
        return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
      };
      return ApiError(status, text("code"), text("message"), text("field"));
    }
  } catch (const json::exception&) {
  }
  std::string text = body.substr(0, 300);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return ApiError(status, "http_" + std::to_string(status),
                  text.empty() ? "HTTP status " + std::to_string(status) : text, "");
}

json json_of(const std::string& body, const std::string& what) {
  if (body.empty()) return nullptr;
  try {
    return json::parse(body);
  } catch (const json::parse_error& e) {
    throw BadAnswerError("the server's answer to " + what + " is not JSON: " + e.what());
  }
}

std::string actor() {
  const char* user = std::getenv("USER");
  return user != nullptr && *user != '\0' ? user : "adit";
}

}  // namespace

int exit_status_of_http(int http_status) {
  if (http_status >= 200 && http_status < 300) return kExitOk;
  if (http_status == 401) return kExitUnauthorized;
  if (http_status >= 400 && http_status < 500) return kExitRefused;
  return kExitServerError;
}

ApiError::ApiError(int status, std::string code, std::string message, std::string field)
    : std::runtime_error(code + ": " + message),
      status_(status),
      code_(std::move(code)),
      message_(std::move(message)),
      field_(std::move(field)) {}

std::string path_segment(std::string_view id) { return percent_encode(id); }

ApiClient::ApiClient(ApiOptions options) : options_(std::move(options)) {
  static const std::regex kUrl(
      R"(^(https?)://([A-Za-z0-9.\-]+|\[[0-9A-Fa-f:.]+\])(:([0-9]{1,5}))?(/.*)?$)");
  std::smatch m;
  if (!std::regex_match(options_.server, m, kUrl)) {
    throw std::invalid_argument("--server: '" + options_.server +
                                "' is not a server URL; expected http://HOST[:PORT] (e.g. "
                                "http://127.0.0.1:8470)");
  }
  if (m[4].matched && std::stoi(m[4].str()) > 65535) {  // 1..5 digits: stoi cannot fail
    throw std::invalid_argument("--server: port " + m[4].str() + " is not in 1..65535");
  }
  if (!(options_.timeout_s > 0.0) || !std::isfinite(options_.timeout_s)) {
    throw std::invalid_argument("--timeout: expected seconds > 0");
  }
  prefix_ = m[5].str();
  while (!prefix_.empty() && prefix_.back() == '/') prefix_.pop_back();
  http_ = std::make_unique<httplib::Client>(m[1].str() + "://" + m[2].str() + m[3].str());
  if (!http_->is_valid()) {
    throw std::invalid_argument("--server: '" + options_.server + "' cannot be used");
  }
  const auto timeout = std::chrono::duration<double>(options_.timeout_s);
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(timeout);
  http_->set_connection_timeout(us);
  http_->set_read_timeout(us);
  http_->set_write_timeout(us);
  http_->set_url_encode(false);  // target() encodes
  http_->set_keep_alive(true);
  if (!options_.token.empty()) http_->set_bearer_token_auth(options_.token);
  http_->set_default_headers(
      {{"Accept", "application/json"}, {"User-Agent", "adit-cli"}, {"X-Adit-Actor", actor()}});
}

ApiClient::~ApiClient() = default;

std::string ApiClient::target(const std::string& path, const Query& query) const {
  std::string t = prefix_ + kBase + path;
  char sep = '?';
  for (const auto& [k, v] : query) {
    t += sep + percent_encode(k) + "=" + percent_encode(v, ",");
    sep = '&';
  }
  return t;
}

namespace {

// The answer of a request, or the exception its failure means.
const httplib::Response& answered(const httplib::Result& r, const std::string& server,
                                  double timeout_s) {
  if (r) return r.value();
  const httplib::Error e = r.error();
  std::string why;
  switch (e) {
    case httplib::Error::Read:
    case httplib::Error::Write:
      why = "no answer within " + std::to_string(static_cast<long>(std::ceil(timeout_s))) +
            " s (--timeout), or the connection was lost";
      break;
    case httplib::Error::ConnectionTimeout:
      why = "no connection within " + std::to_string(static_cast<long>(std::ceil(timeout_s))) +
            " s (--timeout)";
      break;
    case httplib::Error::Connection:
      why = "no connection (is adit-server running there, and --server right?)";
      break;
    default: why = httplib::to_string(e);
  }
  throw UnreachableError("cannot reach the server at " + server + ": " + why);
}

}  // namespace

json ApiClient::get(const std::string& path, const Query& query) {
  const std::string t = target(path, query);
  const auto r = http_->Get(t);
  const auto& res = answered(r, options_.server, options_.timeout_s);
  if (exit_status_of_http(res.status) != kExitOk) throw error_of(res.status, res.body);
  return json_of(res.body, "GET " + t);
}

std::string ApiClient::get_text(const std::string& path, std::string_view content_type) {
  const std::string t = target(path, {});
  const auto r = http_->Get(t);
  const auto& res = answered(r, options_.server, options_.timeout_s);
  if (exit_status_of_http(res.status) != kExitOk) throw error_of(res.status, res.body);
  const std::string type = res.get_header_value("Content-Type");
  if (type.rfind(content_type, 0) != 0) {
    throw BadAnswerError("the server's answer to GET " + t + " is '" + type + "', not " +
                         std::string(content_type));
  }
  return res.body;
}

json ApiClient::post(const std::string& path, const json& body, const Query& query) {
  const std::string t = target(path, query);
  const auto r = http_->Post(t, body.dump(), "application/json");
  const auto& res = answered(r, options_.server, options_.timeout_s);
  if (exit_status_of_http(res.status) != kExitOk) throw error_of(res.status, res.body);
  return json_of(res.body, "POST " + t);
}

json ApiClient::del(const std::string& path) {
  const std::string t = target(path, {});
  const auto r = http_->Delete(t);
  const auto& res = answered(r, options_.server, options_.timeout_s);
  if (exit_status_of_http(res.status) != kExitOk) throw error_of(res.status, res.body);
  return json_of(res.body, "DELETE " + t);
}

json ApiClient::get_all(const std::string& path, Query query, std::size_t limit) {
  json items = json::array();
  json next = nullptr;
  query.emplace_back("limit", "");
  const std::size_t limit_at = query.size() - 1;
  while (items.size() < limit) {
    query[limit_at].second = std::to_string(std::min<std::size_t>(1000, limit - items.size()));
    json page = get(path, query);
    if (!page.is_object() || !page.contains("items") || !page["items"].is_array()) {
      throw BadAnswerError("the server's answer to GET " + target(path, query) +
                           " is not a list {items, next}");
    }
    for (auto& item : page["items"]) items.push_back(std::move(item));
    next = page.value("next", json(nullptr));
    if (!next.is_string() || next.get<std::string>().empty()) {
      next = nullptr;
      break;
    }
    if (query.size() == limit_at + 1) query.emplace_back("after", "");
    query.back().second = next.get<std::string>();
  }
  return json{{"items", std::move(items)}, {"next", std::move(next)}};
}

json ApiClient::upload(const std::string& path, const Query& query,
                       const std::filesystem::path& file, const UploadProgress& progress) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  if (ec || !in || !std::filesystem::is_regular_file(file)) {
    throw std::invalid_argument(file.string() + ": cannot be read (a map file is expected)");
  }
  const std::string t = target(path, query);
  bool read_failed = false;
  const auto r = http_->Post(
      t, static_cast<std::size_t>(size),
      [&](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        std::vector<char> buf(std::min<std::size_t>(length, 1 << 16));
        in.seekg(static_cast<std::streamoff>(offset));
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        const auto got = static_cast<std::size_t>(in.gcount());
        if (got == 0) {
          read_failed = true;
          return false;
        }
        if (!sink.write(buf.data(), got)) return false;
        if (progress) progress(offset + got, size);
        return true;
      },
      "application/octet-stream");
  if (read_failed) throw std::invalid_argument(file.string() + ": read failed while uploading");
  const auto& res = answered(r, options_.server, options_.timeout_s);
  if (exit_status_of_http(res.status) != kExitOk) throw error_of(res.status, res.body);
  return json_of(res.body, "POST " + t);
}

std::uint64_t ApiClient::post_download(const std::string& path,
                                       const std::function<bool(const char*, std::size_t)>& sink) {
  httplib::Request req;
  req.method = "POST";
  req.path = target(path, {});
  req.headers = {{"Accept", "application/vnd.sqlite3, application/octet-stream, */*"},
                 {"User-Agent", "adit-cli"},
                 {"X-Adit-Actor", actor()}};
  int status = 0;
  std::string error_body;
  std::uint64_t received = 0;
  bool aborted = false;
  req.response_handler = [&](const httplib::Response& res) {
    status = res.status;
    return true;
  };
  req.content_receiver = [&](const char* data, std::size_t n, std::uint64_t, std::uint64_t) {
    if (exit_status_of_http(status) != kExitOk) {
      if (error_body.size() < 1 << 16) error_body.append(data, n);
      return true;
    }
    received += n;
    if (!sink(data, n)) {
      aborted = true;
      return false;
    }
    return true;
  };
  const auto r = http_->send(req);
  if (aborted) throw std::runtime_error("aborted");
  const auto& res = answered(r, options_.server, options_.timeout_s);
  if (exit_status_of_http(res.status) != kExitOk) throw error_of(res.status, error_body);
  return received;
}

void ApiClient::stream(const std::string& path, const Query& query,
                       const std::vector<std::pair<std::string, std::string>>& headers,
                       const std::function<bool(std::string_view)>& chunk, double idle_timeout_s) {
  httplib::Request req;
  req.method = "GET";
  req.path = target(path, query);
  req.headers = {
      {"Accept", "text/event-stream"}, {"Cache-Control", "no-cache"}, {"User-Agent", "adit-cli"}};
  for (const auto& h : headers) req.headers.emplace(h.first, h.second);
  int status = 0;
  std::string error_body;
  bool stopped_by_chunk = false;
  req.response_handler = [&](const httplib::Response& res) {
    status = res.status;
    return true;
  };
  req.content_receiver = [&](const char* data, std::size_t n, std::uint64_t, std::uint64_t) {
    if (status != 200) {
      if (error_body.size() < 1 << 16) error_body.append(data, n);
      return true;
    }
    if (!chunk(std::string_view(data, n))) {
      stopped_by_chunk = true;
      return false;
    }
    return true;
  };
  http_->set_read_timeout(std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::duration<double>(idle_timeout_s)));
  const auto r = http_->send(req);
  http_->set_read_timeout(std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::duration<double>(options_.timeout_s)));
  if (stopped_by_chunk) return;
  if (!r && status == 200) {  // the stream broke after it began
    if (r.error() == httplib::Error::Canceled) return;
    throw UnreachableError("the event stream from " + options_.server +
                           " was lost: " + httplib::to_string(r.error()));
  }
  const auto& res = answered(r, options_.server, idle_timeout_s);
  if (res.status != 200) {
    if (exit_status_of_http(res.status) != kExitOk) throw error_of(res.status, error_body);
    throw BadAnswerError("GET " + req.path + " answered " + std::to_string(res.status) +
                         ", not 200 with an event stream");
  }
}

void ApiClient::stop() { http_->stop(); }

}  // namespace adit::cli_client
