// OriginPolicy (web/origin_policy.h) as a unit: which Host and Origin headers
// may drive the arm, for a loopback, a named and a wildcard bind. The server
// test sends the same headers through real sockets (foreign origins refused).
#include "web/origin_policy.h"

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace seabed::web {
namespace {

TEST(OriginPolicy, ALoopbackServerTakesItsOwnNamesOnItsOwnPortsAndNothingElse) {
  OriginPolicy p("127.0.0.1", {});
  p.set_ports(8080, 8081);
  for (const std::string host : {"127.0.0.1:8080", "localhost:8080", "LOCALHOST:8080", "[::1]:8080", ""})
    EXPECT_EQ(p.check_host(host, false), "") << host;
  EXPECT_EQ(p.check_host("127.0.0.1:8081", true), "");
  // DNS rebinding: another name, or the right name on the other port.
  for (const std::string host : {"evil.example:8080", "127.0.0.1:8081", "127.0.0.1", "127.0.0.1:80x", "[::1:8080",
                                 "127.0.0.2:8080"}) {
    const std::string why = p.check_host(host, false);
    EXPECT_NE(why, "") << host;
    EXPECT_NE(why.find("Host"), std::string::npos) << why;
  }
  EXPECT_NE(p.check_host("127.0.0.1:8080", true), "") << "the WebSocket side has its own port";
}

TEST(OriginPolicy, OnlyThePagesOfThisServerOrAnAllowedOriginMayDriveTheArm) {
  OriginPolicy p("127.0.0.1", {});
  p.set_ports(8080, 8081);
  for (const std::string origin : {"http://127.0.0.1:8080", "http://localhost:8080", "HTTP://LocalHost:8080/", ""})
    EXPECT_EQ(p.check_origin(origin, "127.0.0.1:8080"), "") << origin;
  for (const std::string& origin : std::initializer_list<std::string>{"http://evil.example", "http://evil.example:8080", "http://127.0.0.1:9999",
                                   "https://127.0.0.1:8080", "null", "file://", "http://127.0.0.1:8080/path",
                                   "http://user@127.0.0.1:8080", std::string(5000, 'a')}) {
    const std::string why = p.check_origin(origin, "127.0.0.1:8080");
    EXPECT_NE(why, "") << origin;
    EXPECT_LT(why.size(), 400u) << "a long Origin is not echoed whole";
  }
  OriginPolicy allowed("127.0.0.1", {"https://lab.example:8443", "not an origin"});
  allowed.set_ports(8080, 8081);
  EXPECT_EQ(allowed.check_origin("https://lab.example:8443", "lab.example:8443"), "");
  EXPECT_EQ(allowed.check_host("lab.example:443", false), "") << "behind a proxy the port may be any";
  EXPECT_NE(allowed.check_origin("https://lab.example:9999", "lab.example:8443"), "");
}

TEST(OriginPolicy, AWildcardBindTakesAnyHostButOnlyPagesFromTheNameTheRequestCameTo) {
  OriginPolicy p("0.0.0.0", {});
  p.set_ports(8080, 8081);
  EXPECT_EQ(p.check_host("robot-lab.local:8080", false), "");
  EXPECT_EQ(p.check_origin("http://robot-lab.local:8080", "robot-lab.local:8080"), "");
  EXPECT_NE(p.check_origin("http://evil.example:8080", "robot-lab.local:8080"), "");
}

TEST(OriginPolicy, NormalisesOriginsToSchemeHostAndPortOrRefusesThem) {
  EXPECT_EQ(OriginPolicy::normalise_origin("HTTP://Lab.Example:8080/"), "http://lab.example:8080");
  EXPECT_EQ(OriginPolicy::normalise_origin("https://[::1]:8443"), "https://[::1]:8443");
  for (const std::string bad : {"ftp://x", "lab.example:8080", "http://", "http://x:port", "http://a b", "http://x/y"})
    EXPECT_EQ(OriginPolicy::normalise_origin(bad), "") << bad;
}

}  // namespace
}  // namespace seabed::web
