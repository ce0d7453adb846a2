#pragma once

// Shared by the api_routes*.cpp files: reading request bodies and queries, whole lists and
// filtered pages over the store's paged queries, and the route groups each file adds.

#include "adit/server/api_json.hpp"
#include "adit/server/api_routes.hpp"
#include "adit/server/http_api.hpp"
#include "adit/server/json_reader.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace adit::server::api {

using Context = std::shared_ptr<const ApiContext>;

/// Reads request bodies: no origin, so a failure is "$.field: why" (field "field").
inline const JsonReader& body_reader() {
  static const JsonReader reader("");
  return reader;
}

/// The request's JSON body, which must be an object with members among `keys` only.
[[nodiscard]] json object_body(const ApiRequest& req, std::initializer_list<const char*> keys);

/// The text member `key` of a body: required, non-empty.
[[nodiscard]] std::string required_text(const json& body, const char* key);

/// The optional id array `key` of a body ([] when absent), each a positive integer.
[[nodiscard]] std::vector<std::int64_t> id_array(const json& body, const char* key);

/// `?name=` by one of `names` (a to_string of each of `values`); nullopt when absent; 400
/// naming the parameter and listing the accepted names otherwise.
template <typename E>
std::optional<E> enum_query(const ApiRequest& req, const std::string& name,
                            std::initializer_list<E> values) {
  const auto text = req.query_value(name);
  if (!text) return std::nullopt;
  std::string accepted;
  for (const E v : values) {
    if (to_string(v) == *text) return v;
    accepted += (accepted.empty() ? "" : ", ") + std::string(to_string(v));
  }
  throw ApiError::bad_request(name + ": '" + *text + "' is not accepted; expected " + accepted,
                              name);
}

/// `[since, until]` of the query (Unix seconds or ISO 8601), unbounded where absent; 400
/// naming `until` when it lies before `since`.
[[nodiscard]] std::pair<double, double> time_range(const ApiRequest& req);

/// Every item of a paged store query `fetch(Page) -> PageOf<T>`, page after page.
template <typename T, typename Fetch>
std::vector<T> all_of(Fetch&& fetch) {
  std::vector<T> out;
  storage::Page page;
  page.limit = storage::Page::kMaxLimit;
  for (;;) {
    storage::PageOf<T> got = fetch(page);
    for (T& item : got.items) out.push_back(std::move(item));
    if (!got.more || got.items.empty()) return out;
    page.after = got.next;
  }
}

/// One page of the items of `fetch` that `keep` accepts: store pages of `page.limit` are
/// read in turn while their kept items fit the page (a store page is never cut in two, so
/// `next`, the cursor of the page after, is where a store page starts). `more` when items
/// may follow.
template <typename T, typename Fetch, typename Keep>
storage::PageOf<T> filtered_page(storage::Page page, Fetch&& fetch, Keep&& keep) {
  storage::PageOf<T> out;
  storage::Page scan = page;
  for (;;) {
    storage::PageOf<T> got = fetch(scan);
    std::vector<T> kept;
    for (T& item : got.items) {
      if (keep(item)) kept.push_back(std::move(item));
    }
    if (out.items.size() + kept.size() > page.limit) {
      out.more = true;
      out.next = scan.after;  // never empty here: the first store page always fits
      return out;
    }
    for (T& item : kept) out.items.push_back(std::move(item));
    if (!got.more || got.items.empty()) return out;
    scan.after = got.next;
  }
}

/// The route groups (one file each).
void add_map_routes(HttpApi& api, const Context& ctx);    // maps, sites, tasks
void add_fleet_routes(HttpApi& api, const Context& ctx);  // robots, missions, schedules

}  // namespace adit::server::api
