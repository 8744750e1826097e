#include "web/browser_text.h"

#include <gtest/gtest.h>

namespace seabed::web {
namespace {

TEST(BrowserText, KeepsTheFileNameOfAnAbsolutePath) {
  EXPECT_EQ(strip_paths("/home/me/seabed/assets/scenarios/table_contact.json: /control/contact_hysteresis_N: "
                        "expected a force in [0, contact_threshold_N), got 3",
                        {}),
            "table_contact.json: /control/contact_hysteresis_N: expected a force in [0, contact_threshold_N), got 3");
}

TEST(BrowserText, KeepsTheFileNameOfARelativePath) {
  EXPECT_EQ(strip_paths("cannot read assets/robots/x5/meshes/link3.obj.", {}), "cannot read link3.obj.");
  EXPECT_EQ(strip_paths("see ../out/run/metrics.json", {}), "see metrics.json");
}

TEST(BrowserText, LeavesJsonPointersRoutesAndPlainWordsAlone) {
  const std::string text =
      "/world/phantoms/0/radius_m: expected a length in (0, 2] m; load_scenario takes one of /api/scenarios' files, "
      "e.g. 1.5 or a/b";
  EXPECT_EQ(strip_paths(text, {}), text);
}

TEST(BrowserText, LeavesUrlsWhole) {
  // An origin refused (web/origin_policy.h) names the site, whose host looks like a file name.
  const std::string text = "refused: Origin \"http://evil.example\" is not this server's viewer; see https://a.example/x.html";
  EXPECT_EQ(strip_paths(text, {}), text);
}

TEST(BrowserText, DropsTheServersOwnFoldersAlsoWithoutAFileName) {
  const std::vector<std::string> folders = {"/srv/seabed", "/srv/seabed/out/run1", "/root"};
  EXPECT_EQ(strip_paths("the server is replaying /srv/seabed/out/run1: sets are refused", folders),
            "the server is replaying run1: sets are refused");
  EXPECT_EQ(strip_paths("/srv/seabed/assets/scenarios/pick.json: bad", folders), "pick.json: bad");
  EXPECT_EQ(strip_paths("no such folder /root/tmp", folders), "no such folder tmp");
  // A name that only begins like a folder is not that folder.
  EXPECT_EQ(strip_paths("/srv/seabedx is elsewhere", folders), "/srv/seabedx is elsewhere");
}

TEST(BrowserText, ClipsAnEchoAt80BytesBetweenUtf8Characters) {
  EXPECT_EQ(clip_echo("short"), "short");
  EXPECT_EQ(clip_echo(std::string(80, 'a')), std::string(80, 'a'));
  EXPECT_EQ(clip_echo(std::string(81, 'a')), std::string(80, 'a') + "...");
  // 79 ASCII bytes then a two-byte character across the cut: the character goes whole.
  EXPECT_EQ(clip_echo(std::string(79, 'a') + "\xc3\xa9" + "b"), std::string(79, 'a') + "...");
}

TEST(BrowserText, BoundsEveryLongRunAndTheWholeText) {
  const std::string value(5000, 'x');
  const std::string bounded = bound_echoes("pick.json: --set a.b=\"" + value + "\": expected a number");
  EXPECT_EQ(bounded, "pick.json: --set " + std::string("a.b=\"") + std::string(75, 'x') + "... expected a number");
  std::string many;
  for (int i = 0; i < 500; ++i) many += "word ";
  const std::string whole = bound_echoes(many);
  EXPECT_LE(whole.size(), 1003u);
  EXPECT_TRUE(whole.ends_with("...")) << whole;
  EXPECT_EQ(bound_echoes("expected a force in (0, 1000] N, got -6"), "expected a force in (0, 1000] N, got -6");
}

}  // namespace
}  // namespace seabed::web
