// Key files: generation, the zcert-style format, permissions, allow-lists and their errors.
#include "curve_keys.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>

#include "../support/temp_dir.h"
#include "security_cli.h"

namespace sph::net {
namespace {

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

mode_t mode_of(const std::filesystem::path& path) {
  struct stat info {};
  EXPECT_EQ(::stat(path.c_str(), &info), 0);
  return info.st_mode & 0777;
}

TEST(CurveKeys, GeneratedPairIsValidZ85AndConsistent) {
  const KeyPair keys = generate_key_pair();
  EXPECT_EQ(z85_key_problem(keys.public_key), "");
  EXPECT_EQ(z85_key_problem(keys.secret_key), "");
  EXPECT_EQ(public_key_of(keys.secret_key), keys.public_key);
  EXPECT_NE(generate_key_pair().public_key, keys.public_key);
}

TEST(CurveKeys, Z85ProblemsAreNamed) {
  EXPECT_NE(z85_key_problem("short").find("got 5"), std::string::npos);
  const std::string with_space(39, 'a');
  EXPECT_NE(z85_key_problem(with_space + " ").find("' '"), std::string::npos);
}

TEST(CurveKeys, WrittenFilesReadBackWithModes) {
  test::TempDir dir;
  const KeyPair keys = generate_key_pair();
  const auto files = write_key_pair(keys, dir.path() / "keys", "laptop");
  EXPECT_EQ(files.public_file.filename(), "laptop.key");
  EXPECT_EQ(files.secret_file.filename(), "laptop.key_secret");
  EXPECT_EQ(mode_of(files.secret_file), 0600u);

  const KeyPair pub = read_certificate(files.public_file);
  EXPECT_EQ(pub.public_key, keys.public_key);
  EXPECT_TRUE(pub.secret_key.empty());
  const KeyPair sec = read_secret_certificate(files.secret_file);
  EXPECT_EQ(sec.public_key, keys.public_key);
  EXPECT_EQ(sec.secret_key, keys.secret_key);

  // The public file must not leak the secret.
  std::ifstream in(files.public_file);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str().find(keys.secret_key), std::string::npos);
  EXPECT_NE(text.str().find("public-key = \"" + keys.public_key + "\""), std::string::npos);
}

TEST(CurveKeys, RefusesToOverwriteUnlessForced) {
  test::TempDir dir;
  write_key_pair(generate_key_pair(), dir.path(), "server");
  EXPECT_THROW(write_key_pair(generate_key_pair(), dir.path(), "server"), KeyError);
  const KeyPair fresh = generate_key_pair();
  write_key_pair(fresh, dir.path(), "server", /*overwrite=*/true);
  EXPECT_EQ(read_certificate(dir.path() / "server.key").public_key, fresh.public_key);
}

TEST(CurveKeys, SecretCertificateChecks) {
  test::TempDir dir;
  const auto files = write_key_pair(generate_key_pair(), dir.path(), "k");
  // The public file is not a secret certificate.
  try {
    read_secret_certificate(files.public_file);
    FAIL() << "expected KeyError";
  } catch (const KeyError& e) {
    EXPECT_NE(std::string(e.what()).find("key_secret"), std::string::npos) << e.what();
  }
  // A world-readable secret key is refused with the chmod fix.
  ::chmod(files.secret_file.c_str(), 0644);
  try {
    read_secret_certificate(files.secret_file);
    FAIL() << "expected KeyError";
  } catch (const KeyError& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
  }
}

TEST(CurveKeys, MismatchedPairIsRefused) {
  const KeyPair a = generate_key_pair(), b = generate_key_pair();
  const std::string text = "curve\n    public-key = \"" + a.public_key + "\"\n    secret-key = \"" +
                           b.secret_key + "\"\n";
  EXPECT_THROW(parse_certificate(text, "mixed"), KeyError);
}

TEST(CurveKeys, ParsesBareKeyAndIgnoresOtherSections) {
  const KeyPair keys = generate_key_pair();
  EXPECT_EQ(parse_certificate(keys.public_key + "\n", "bare").public_key, keys.public_key);
  const std::string text = "# comment\nmetadata\n    name = \"x\"\ncurve\n    public-key = \"" +
                           keys.public_key + "\"\n";
  EXPECT_EQ(parse_certificate(text, "cert").public_key, keys.public_key);
  EXPECT_THROW(parse_certificate("metadata\n", "empty"), KeyError);
  EXPECT_THROW(parse_certificate("curve\n    public-key = \"tooshort\"\n", "bad"), KeyError);
}

TEST(CurveKeys, MissingFileSaysHowToMakeOne) {
  try {
    read_certificate("/nonexistent/server.key");
    FAIL() << "expected KeyError";
  } catch (const KeyError& e) {
    EXPECT_NE(std::string(e.what()).find("sphctl keygen"), std::string::npos) << e.what();
  }
}

TEST(AllowList, FolderOfPublicKeys) {
  test::TempDir dir;
  const KeyPair a = generate_key_pair(), b = generate_key_pair();
  std::filesystem::create_directories(dir.path() / "allow");
  write_text(dir.path() / "allow" / "a.key", certificate_text(a, false));
  write_text(dir.path() / "allow" / "b.key", certificate_text(b, false));
  write_text(dir.path() / "allow" / "README", "not a key, ignored");
  const auto keys = read_allow_list(dir.path() / "allow");
  EXPECT_EQ(keys, (std::set<std::string>{a.public_key, b.public_key}));

  // A secret key in the folder is an error, not silently used.
  write_text(dir.path() / "allow" / "a.key_secret", certificate_text(a, true));
  EXPECT_THROW(read_allow_list(dir.path() / "allow"), KeyError);
}

TEST(AllowList, EmptyFolderIsAnError) {
  test::TempDir dir;
  EXPECT_THROW(read_allow_list(dir.path()), KeyError);
}

TEST(AllowList, FileOfBareKeysWithComments) {
  test::TempDir dir;
  const KeyPair a = generate_key_pair(), b = generate_key_pair();
  write_text(dir.path() / "list",
             "# laptop\n" + a.public_key + "\n\n# desk\n" + b.public_key + "\n");
  EXPECT_EQ(read_allow_list(dir.path() / "list"),
            (std::set<std::string>{a.public_key, b.public_key}));
  write_text(dir.path() / "bad", a.public_key + "\nnot a key\n");
  try {
    read_allow_list(dir.path() / "bad");
    FAIL() << "expected KeyError";
  } catch (const KeyError& e) {
    EXPECT_NE(std::string(e.what()).find(":2:"), std::string::npos) << e.what();
  }
}

TEST(AllowList, SingleCertificateFileButNotASecretOne) {
  test::TempDir dir;
  const KeyPair a = generate_key_pair();
  write_text(dir.path() / "a.key", certificate_text(a, false));
  EXPECT_EQ(read_allow_list(dir.path() / "a.key"), std::set<std::string>{a.public_key});
  write_text(dir.path() / "a.key_secret", certificate_text(a, true));
  EXPECT_THROW(read_allow_list(dir.path() / "a.key_secret"), KeyError);
}

TEST(Keygen, WritesPairAndReportsPublicKey) {
  test::TempDir dir;
  std::ostringstream out, err;
  EXPECT_EQ(run_keygen({"server", dir.path(), false}, out, err), 0) << err.str();
  const KeyPair keys = read_secret_certificate(dir.path() / "server.key_secret");
  EXPECT_NE(out.str().find(keys.public_key), std::string::npos);
  // A second run without --force fails with a message, and keeps the first pair.
  std::ostringstream out2, err2;
  EXPECT_EQ(run_keygen({"server", dir.path(), false}, out2, err2), 1);
  EXPECT_NE(err2.str().find("exists already"), std::string::npos) << err2.str();
  EXPECT_EQ(read_certificate(dir.path() / "server.key").public_key, keys.public_key);
}

}  // namespace
}  // namespace sph::net
