// The credential check against files the openssl command line makes
// (tests/security/make_test_credentials.sh): one good set, then one bad variant per rule,
// each refused with a message naming the file and the reason.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>

#include "security/credentials.hpp"

namespace {

namespace fs = std::filesystem;
using ddmr::security::check_credentials;
using ddmr::security::CredentialError;
using ddmr::security::CredentialFiles;

using Time = std::chrono::system_clock::time_point;

Time utc(int year, int month, int day) {
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = 12;
  return std::chrono::system_clock::from_time_t(timegm(&tm));
}

// Inside every validity period of the good set (see the script's dates).
const auto good_time = utc(2026, 6, 1);

class Credentials : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "ddmr-credentials-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir = pattern;
    const std::string command = "bash " DDMR_SOURCE_DIR "/tests/security/make_test_credentials.sh " + dir.string();
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    files = {path("identity_ca/cert.pem"),    path("cert.pem"),       path("key.pem"),
             path("permissions_ca/cert.pem"), path("governance.p7s"), path("permissions.p7s")};
  }
  void TearDown() override { fs::remove_all(dir); }

  std::string path(const std::string& name) const { return (dir / name).string(); }

  // The message check_credentials refuses `files` with at `now` ("" if it accepts them).
  std::string refusal(Time now = good_time) const {
    try {
      check_credentials(files, now);
    } catch (const CredentialError& error) {
      return error.what();
    }
    return "";
  }

  // The reason of the refusal at `now`, if its message names the file `field` first;
  // else the whole message, which no expected reason equals.
  std::string reason_at(std::string CredentialFiles::*field, Time now) const {
    const std::string message = refusal(now), prefix = files.*field + ": ";
    return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : "(not naming that file) " + message;
  }

  // The same with the file `field` replaced by `name` (in the test directory) first.
  std::string reason_with(std::string CredentialFiles::*field, const std::string& name, Time now = good_time) {
    files.*field = path(name);
    return reason_at(field, now);
  }

  fs::path dir;
  CredentialFiles files;
};

TEST_F(Credentials, a_good_set_passes) { EXPECT_EQ(refusal(), ""); }

TEST_F(Credentials, a_missing_file_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::private_key, "no-such-key.pem"), "no such file");
}

TEST_F(Credentials, a_directory_in_place_of_a_file_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::identity_ca, "identity_ca"), "is a directory, not a file");
}

TEST_F(Credentials, a_fifo_in_place_of_a_file_is_refused_without_blocking) {
  ASSERT_EQ(mkfifo(path("governance.fifo").c_str(), 0600), 0);
  EXPECT_EQ(reason_with(&CredentialFiles::governance, "governance.fifo"), "is not a regular file");
}

TEST_F(Credentials, a_file_without_read_permission_is_refused) {
  if (geteuid() == 0) GTEST_SKIP() << "root reads any file: no permission can be denied to this test";
  fs::permissions(files.identity_cert, fs::perms::none);
  EXPECT_EQ(reason_at(&CredentialFiles::identity_cert, good_time), "cannot be read (Permission denied)");
}

TEST_F(Credentials, a_file_that_is_not_pem_is_refused) {
  std::ofstream(path("cert.der")) << "certainly not a certificate\n";
  EXPECT_EQ(reason_with(&CredentialFiles::identity_cert, "cert.der"),
            "not PEM (no -----BEGIN line); expected a PEM certificate");
}

TEST_F(Credentials, a_key_in_place_of_a_certificate_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::identity_cert, "key.pem"), "holds no PEM certificate");
}

TEST_F(Credentials, a_certificate_in_place_of_the_key_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::private_key, "cert.pem"), "holds no PEM private key");
}

TEST_F(Credentials, a_pem_file_in_place_of_smime_is_refused) {
  const std::string reason = reason_with(&CredentialFiles::permissions, "cert.pem");
  EXPECT_EQ(reason.rfind("not S/MIME (", 0), 0u) << reason;
}

TEST_F(Credentials, an_identity_cert_that_expired_is_refused) {
  EXPECT_EQ(reason_at(&CredentialFiles::identity_cert, utc(2036, 1, 1)), "expired on 2035-01-01 00:00:00 UTC");
}

TEST_F(Credentials, an_identity_cert_not_yet_valid_is_refused) {
  EXPECT_EQ(reason_at(&CredentialFiles::identity_cert, utc(2020, 6, 1)), "not valid before 2021-01-01 00:00:00 UTC");
}

TEST_F(Credentials, an_identity_ca_not_yet_valid_is_refused) {
  EXPECT_EQ(reason_at(&CredentialFiles::identity_ca, utc(2019, 6, 1)), "not valid before 2020-01-01 00:00:00 UTC");
}

TEST_F(Credentials, an_expired_permissions_ca_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::permissions_ca, "short_lived_ca/cert.pem", utc(2031, 1, 1)),
            "expired on 2030-01-01 00:00:00 UTC");
}

TEST_F(Credentials, a_cert_issued_by_another_ca_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::identity_cert, "cert_from_other_ca.pem"),
            "not issued by the identity CA " + files.identity_ca + " (unable to get local issuer certificate)");
}

TEST_F(Credentials, a_cert_signed_with_sha384_is_refused_as_fast_dds_refuses_it) {
  EXPECT_EQ(reason_with(&CredentialFiles::identity_cert, "cert_sha384.pem"),
            "signed with ecdsa-with-SHA384; Fast DDS 2.9.1 accepts only ecdsa-with-SHA256, sha256WithRSAEncryption or "
            "sha1WithRSAEncryption");
}

TEST_F(Credentials, the_key_of_another_cert_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::private_key, "key_of_another_cert.pem"),
            "is not the key of the certificate " + files.identity_cert);
}

TEST_F(Credentials, governance_signed_by_another_ca_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::governance, "governance_from_other_ca.p7s"),
            "not signed by the permissions CA " + files.permissions_ca + " (self-signed certificate)");
}

TEST_F(Credentials, governance_signed_as_binary_is_refused_as_fast_dds_refuses_it) {
  EXPECT_EQ(reason_with(&CredentialFiles::governance, "governance_not_text.p7s"),
            "not signed as text/plain (sign with openssl smime -sign -text)");
}

TEST_F(Credentials, governance_without_domain_access_rules_is_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::governance, "governance_without_rules.p7s"),
            "the first element in <dds> is not <domain_access_rules>");
}

TEST_F(Credentials, permissions_tampered_after_signing_are_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::permissions, "permissions_tampered.p7s"),
            "changed after signing (the content does not match its signature)");
}

TEST_F(Credentials, an_empty_permissions_document_is_refused_where_fast_dds_would_crash) {
  EXPECT_EQ(reason_with(&CredentialFiles::permissions, "permissions_empty.p7s"),
            "the first element in <dds> is not <permissions>");
}

TEST_F(Credentials, permissions_for_another_subject_are_refused) {
  EXPECT_EQ(reason_with(&CredentialFiles::permissions, "permissions_for_robot_2.p7s"),
            "no grant has the <subject_name> \"CN=robot-1,O=ddmr test,C=ES\" of " + files.identity_cert +
                " (compared as written, part by part, in this order)");
}

TEST_F(Credentials, a_subject_name_in_openssl_print_order_is_refused_as_fast_dds_refuses_it) {
  const std::string reason = reason_with(&CredentialFiles::permissions, "permissions_reversed_subject.p7s");
  EXPECT_EQ(reason.rfind("no grant has the <subject_name>", 0), 0u) << reason;
}

TEST_F(Credentials, permissions_whose_validity_is_over_are_refused) {
  const std::string reason = reason_at(&CredentialFiles::permissions, utc(2031, 1, 1));
  // `now` is printed in local time: its day depends on the time zone.
  EXPECT_EQ(
      reason.rfind("grant \"robot-1\" is valid from 2021-01-01T00:00:00 to 2030-01-01T00:00:00, not at 2031-01-0", 0),
      0u)
      << reason;
}

}  // namespace
