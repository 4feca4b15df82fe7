// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/http_routes.hpp"

#include <doctest/doctest.h>

#include <array>
#include <string>

using namespace tachy::app;

namespace {
const std::array<WebAsset, 2> kAssets{{{"/index.html", "<!DOCTYPE html>"}, {"/status.js", "\"use strict\";"}}};
}  // namespace

TEST_CASE("GET and HEAD serve the embedded files, / being index.html, a query ignored") {
  for (const auto* method : {"GET", "HEAD"}) {
    const auto answer = answer_request(method, "/", "", kAssets);
    CHECK(answer.status == 200);
    CHECK(answer.body == "<!DOCTYPE html>");
    CHECK(answer.content_type == "text/html; charset=utf-8");
    CHECK(answer.etag == etag_of("<!DOCTYPE html>"));
  }
  const auto script = answer_request("GET", "/status.js?v=2", "", kAssets);
  CHECK(script.status == 200);
  CHECK(script.content_type == "text/javascript; charset=utf-8");
}

TEST_CASE("unknown paths are 404, other methods 405 with Allow, /rpc without upgrade 426") {
  CHECK(answer_request("GET", "/missing.html", "", kAssets).status == 404);
  CHECK(answer_request("GET", "/../index.html", "", kAssets).status == 404);
  CHECK(answer_request("GET", "index.html", "", kAssets).status == 404);
  for (const auto* method : {"POST", "PUT", "DELETE", "OPTIONS", "get"}) {
    const auto answer = answer_request(method, "/", "", kAssets);
    CHECK(answer.status == 405);
    CHECK(answer.allow_get_head);
  }
  CHECK(answer_request("GET", "/rpc", "", kAssets).status == 426);
}

TEST_CASE("If-None-Match naming the file's ETag answers 304 without a body") {
  const std::string etag = etag_of("<!DOCTYPE html>");
  for (const std::string& header : {etag, "\"other\", " + etag, "W/" + etag, std::string("*")}) {
    const auto answer = answer_request("GET", "/index.html", header, kAssets);
    CHECK(answer.status == 304);
    CHECK(answer.body.empty());
  }
  CHECK(answer_request("GET", "/index.html", "\"other\"", kAssets).status == 200);
  CHECK(etag_of("a") != etag_of("b"));
  CHECK(etag_of("a").front() == '"');
}

TEST_CASE("content types follow the extension") {
  CHECK(content_type_of("/a.css") == "text/css; charset=utf-8");
  CHECK(content_type_of("/a.svg") == "image/svg+xml");
  CHECK(content_type_of("/a.png") == "image/png");
  CHECK(content_type_of("/a") == "application/octet-stream");
}

TEST_CASE("a WebSocket upgrade from a browser page needs the daemon's own origin") {
  CHECK(origin_allowed("", "127.0.0.1:7880"));  // no browser
  CHECK(origin_allowed("http://127.0.0.1:7880", "127.0.0.1:7880"));
  CHECK(origin_allowed("http://Controller.local:7880", "controller.local:7880"));
  CHECK_FALSE(origin_allowed("http://evil.example", "127.0.0.1:7880"));
  CHECK_FALSE(origin_allowed("http://127.0.0.1:7881", "127.0.0.1:7880"));
  CHECK_FALSE(origin_allowed("null", "127.0.0.1:7880"));
  CHECK_FALSE(origin_allowed("http://127.0.0.1:7880", ""));
}
