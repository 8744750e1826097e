// web/auth.cc: where a request may carry the token, for HTTP and the
// WebSocket handshake alike.

#include "web/auth.h"

#include <gtest/gtest.h>

namespace seabed::web {
namespace {

TEST(Auth, CookieTokenAtTheStartOrAfterASeparator) {
  EXPECT_EQ(cookie_token("seabed_token=abc"), "abc");
  EXPECT_EQ(cookie_token("theme=dark; seabed_token=abc; x=1"), "abc");
  EXPECT_EQ(cookie_token("a=1;seabed_token=abc"), "abc");
  // Part of another cookie's name is not it.
  EXPECT_EQ(cookie_token("my_seabed_token=evil"), "");
  EXPECT_EQ(cookie_token("my_seabed_token=evil; seabed_token=good"), "good");
  EXPECT_EQ(cookie_token("xseabed_token=seabed_token=v"), "");
  EXPECT_EQ(cookie_token(""), "");
  EXPECT_EQ(cookie_token("seabed_token="), "");
}

TEST(Auth, QueryTokenDecoded) {
  EXPECT_EQ(query_token("/?token=abc"), "abc");
  EXPECT_EQ(query_token("/viewer/?a=1&token=a%20b"), "a b");
  EXPECT_EQ(query_token("/?tokens=abc"), "");
  EXPECT_EQ(query_token("/token=abc"), "");
  EXPECT_EQ(query_token(""), "");
}

TEST(Auth, CheckTokenSaysWhichWayCarriedIt) {
  TokenSeen seen = check_token("T", "Bearer T", "", "");
  EXPECT_TRUE(seen.by_header);
  EXPECT_FALSE(seen.by_query);
  EXPECT_TRUE(seen.any());
  seen = check_token("T", "", "T", "seabed_token=T");
  EXPECT_TRUE(seen.by_query);
  EXPECT_TRUE(seen.by_cookie);
  EXPECT_FALSE(seen.by_header);
  EXPECT_FALSE(check_token("T", "Bearer t", "t", "seabed_token=t").any());
  EXPECT_FALSE(check_token("T", "T", "", "").any());  // the header needs "Bearer "
  // No token configured: nothing carries it (the caller lets everything in).
  EXPECT_FALSE(check_token("", "Bearer ", "", "seabed_token=").any());
}

TEST(Auth, TokenCookieIsHttpOnlyAndStrict) {
  EXPECT_EQ(token_cookie("T"), "seabed_token=T; Path=/; HttpOnly; SameSite=Strict");
}

}  // namespace
}  // namespace seabed::web
