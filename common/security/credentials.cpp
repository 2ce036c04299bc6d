#include "security/credentials.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <tinyxml2.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>
#include <vector>

namespace ddmr::security {
namespace {

template <typename T, void (*Free)(T*)>
struct Freer {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Freer<BIO, BIO_free_all>>;
using Certificate = std::unique_ptr<X509, Freer<X509, X509_free>>;
using PrivateKey = std::unique_ptr<EVP_PKEY, Freer<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Freer<X509_STORE, X509_STORE_free>>;
using StoreContext = std::unique_ptr<X509_STORE_CTX, Freer<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Freer<PKCS7, PKCS7_free>>;
void free_infos(STACK_OF(X509_INFO) * infos) { sk_X509_INFO_pop_free(infos, X509_INFO_free); }
using Infos = std::unique_ptr<STACK_OF(X509_INFO), Freer<STACK_OF(X509_INFO), free_infos>>;

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  ERR_clear_error();
  throw CredentialError(path + ": " + reason);
}

// OpenSSL's error queue, emptied, each error with its data; the first is the cause.
struct OpensslErrors {
  std::vector<std::pair<unsigned long, std::string>> queue;
  const std::string* data_of(int library, int reason) const {
    for (const auto& [code, data] : queue)
      if (ERR_GET_LIB(code) == library && ERR_GET_REASON(code) == reason) return &data;
    return nullptr;
  }
  std::string first() const {
    const char* reason = queue.empty() ? nullptr : ERR_reason_error_string(queue.front().first);
    if (reason == nullptr) return "no OpenSSL reason";
    return queue.front().second.empty() ? reason : reason + (": " + queue.front().second);
  }
};

OpensslErrors take_openssl_errors() {
  OpensslErrors errors;
  const char* data = nullptr;
  int flags = 0;
  for (unsigned long code; (code = ERR_get_error_all(nullptr, nullptr, nullptr, &data, &flags)) != 0;)
    errors.queue.emplace_back(code, data != nullptr && (flags & ERR_TXT_STRING) ? data : "");
  return errors;
}

std::string openssl_reason() { return take_openssl_errors().first(); }

std::string read_file(const std::string& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (status.type() == std::filesystem::file_type::not_found) fail(path, "no such file");
  if (error) fail(path, "cannot be read (" + error.message() + ")");
  if (std::filesystem::is_directory(status)) fail(path, "is a directory, not a file");
  // Not opened: a fifo would block the check until some writer came.
  if (!std::filesystem::is_regular_file(status)) fail(path, "is not a regular file");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!file) fail(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  std::string content;
  char block[4096];
  for (std::size_t n; (n = std::fread(block, 1, sizeof block, file.get())) > 0;) content.append(block, n);
  if (std::ferror(file.get())) fail(path, "cannot be read (read error)");
  if (content.empty()) fail(path, "is empty");
  return content;
}

Bio memory_of(const std::string& content) {
  return Bio(BIO_new_mem_buf(content.data(), static_cast<int>(content.size())));
}

std::string read_pem(const std::string& path, const std::string& expected) {
  std::string content = read_file(path);
  if (content.find("-----BEGIN ") == std::string::npos)
    fail(path, "not PEM (no -----BEGIN line); expected " + expected);
  return content;
}

std::string utc_date(const ASN1_TIME* time) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(time, &tm) != 1) return "an unreadable date";
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

void check_dates(const std::string& path, X509* cert, std::time_t now) {
  if (X509_cmp_time(X509_get0_notBefore(cert), &now) > 0)
    fail(path, "not valid before " + utc_date(X509_get0_notBefore(cert)));
  if (X509_cmp_time(X509_get0_notAfter(cert), &now) < 0) fail(path, "expired on " + utc_date(X509_get0_notAfter(cert)));
}

// Fast DDS 2.9.1 (PKIDH.cpp / Permissions.cpp get_signature_algorithm) knows these three
// only; a CA signed otherwise is silently left out of its store, and nothing verifies.
void check_signature_algorithm(const std::string& path, X509* cert) {
  const X509_ALGOR* algorithm = nullptr;
  X509_get0_signature(nullptr, &algorithm, cert);
  const ASN1_OBJECT* object = nullptr;
  X509_ALGOR_get0(&object, nullptr, nullptr, algorithm);
  char name[128];
  OBJ_obj2txt(name, sizeof name, object, 0);  // the name Fast DDS compares (i2a_ASN1_OBJECT)
  const std::string signature = name;
  if (signature != "ecdsa-with-SHA256" && signature != "sha256WithRSAEncryption" &&
      signature != "sha1WithRSAEncryption")
    fail(path, "signed with " + signature +
                   "; Fast DDS 2.9.1 accepts only ecdsa-with-SHA256, sha256WithRSAEncryption or sha1WithRSAEncryption");
}

// A CA file as Fast DDS loads it (FileProvider::load_ca): every certificate and CRL in it,
// the signature algorithm checked on the first certificate only. Unlike Fast DDS, every
// certificate in it must be valid at `now`: a dead one in a trust file is a mistake.
struct Authority {
  std::string path;
  Store store;
  bool has_crls = false;
};

Authority load_authority(const std::string& path, std::time_t now) {
  const std::string content = read_pem(path, "a PEM certificate");
  Bio bio = memory_of(content);
  Infos infos(PEM_X509_INFO_read_bio(bio.get(), nullptr, nullptr, nullptr));
  if (!infos) fail(path, "not a PEM certificate (" + openssl_reason() + ")");
  Authority ca{path, Store(X509_STORE_new())};
  int certificates = 0;
  for (int i = 0; i < sk_X509_INFO_num(infos.get()); ++i) {
    const X509_INFO* info = sk_X509_INFO_value(infos.get(), i);
    if (info->x509 != nullptr) {
      check_dates(path, info->x509, now);
      if (certificates == 0) check_signature_algorithm(path, info->x509);
      X509_STORE_add_cert(ca.store.get(), info->x509);
      ++certificates;
    }
    if (info->crl != nullptr) {
      X509_STORE_add_crl(ca.store.get(), info->crl);
      ca.has_crls = true;
    }
  }
  if (certificates == 0) fail(path, "holds no PEM certificate");
  // Every verification against this store (chains, S/MIME signers) happens at `now`.
  X509_VERIFY_PARAM_set_time(X509_STORE_get0_param(ca.store.get()), now);
  return ca;
}

Certificate load_certificate(const std::string& path, std::time_t now) {
  const std::string content = read_pem(path, "a PEM certificate");
  Bio bio = memory_of(content);
  Certificate cert(PEM_read_bio_X509_AUX(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) fail(path, "holds no PEM certificate");
  check_dates(path, cert.get(), now);
  check_signature_algorithm(path, cert.get());
  return cert;
}

// As PKIDH.cpp verify_certificate: the same verification flags.
void check_issued_by(const Authority& ca, const std::string& path, X509* cert) {
  StoreContext context(X509_STORE_CTX_new());
  if (X509_STORE_CTX_init(context.get(), ca.store.get(), cert, nullptr) != 1)
    fail(path, "cannot be verified (" + openssl_reason() + ")");
  X509_STORE_CTX_set_flags(context.get(), (ca.has_crls ? X509_V_FLAG_CRL_CHECK : 0) | X509_V_FLAG_CHECK_SS_SIGNATURE |
                                              X509_V_FLAG_POLICY_CHECK);
  if (X509_verify_cert(context.get()) != 1)
    fail(path, "not issued by the identity CA " + ca.path + " (" +
                   X509_verify_cert_error_string(X509_STORE_CTX_get_error(context.get())) + ")");
}

// Refuses an encrypted key rather than letting OpenSSL prompt on the terminal.
int no_password(char*, int, int, void*) { return -1; }

void check_private_key(const std::string& path, X509* cert, const std::string& cert_path) {
  const std::string content = read_pem(path, "a PEM private key");
  Bio bio = memory_of(content);
  PrivateKey key(PEM_read_bio_PrivateKey(bio.get(), nullptr, no_password, nullptr));
  if (!key && content.find("ENCRYPTED") != std::string::npos) fail(path, "is encrypted; the key must be unencrypted");
  if (!key) fail(path, "holds no PEM private key");
  if (X509_check_private_key(cert, key.get()) != 1) fail(path, "is not the key of the certificate " + cert_path);
}

// As Permissions.cpp load_signed_file: SMIME_read_PKCS7, then PKCS7_verify against the
// permissions CA with PKCS7_TEXT (the content must be signed as text/plain) and no
// other certificates. Returns the signed content, MIME header stripped.
std::string verified_content(const Authority& ca, const std::string& path) {
  const std::string content = read_file(path);
  Bio in = memory_of(content);
  BIO* signed_part = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &signed_part));
  Bio detached(signed_part);
  if (!p7) fail(path, "not S/MIME (" + openssl_reason() + ")");
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, ca.store.get(), detached.get(), out.get(), PKCS7_TEXT) != 1) {
    const OpensslErrors errors = take_openssl_errors();
    if (errors.data_of(ERR_LIB_PKCS7, PKCS7_R_DIGEST_FAILURE) ||
        errors.data_of(ERR_LIB_PKCS7, PKCS7_R_SIGNATURE_FAILURE))
      fail(path, "changed after signing (the content does not match its signature)");
    if (const std::string* data = errors.data_of(ERR_LIB_PKCS7, PKCS7_R_CERTIFICATE_VERIFY_ERROR)) {
      const std::string prefix = "Verify error: ";  // then X509_verify_cert_error_string
      const std::string why = data->rfind(prefix, 0) == 0 ? data->substr(prefix.size()) : *data;
      fail(path, "not signed by the permissions CA " + ca.path + " (" + why + ")");
    }
    if (errors.data_of(ERR_LIB_PKCS7, PKCS7_R_SMIME_TEXT_ERROR))
      fail(path, "not signed as text/plain (sign with openssl smime -sign -text)");
    fail(path, "signature refused (" + errors.first() + ")");
  }
  BUF_MEM* buffer = nullptr;
  BIO_get_mem_ptr(out.get(), &buffer);
  return std::string(buffer->data, buffer->length);
}

// The signed XML, its root <dds> and the first element in it, which must be `first`.
const tinyxml2::XMLElement* first_element(tinyxml2::XMLDocument& document, const std::string& path,
                                          const std::string& xml, const char* first) {
  if (document.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    fail(path, std::string("signed content is not XML (") + document.ErrorStr() + ")");
  const tinyxml2::XMLElement* root = document.RootElement();
  if (root == nullptr || std::strcmp(root->Name(), "dds") != 0)
    fail(path, "signed content's root element is not <dds>");
  const tinyxml2::XMLElement* element = root->FirstChildElement();
  if (element == nullptr || std::strcmp(element->Name(), first) != 0)
    fail(path, std::string("the first element in <dds> is not <") + first + ">");
  return element;
}

struct Grant {
  std::string name, subject_name, not_before_text, not_after_text;
  std::time_t not_before = 0, not_after = 0;
};

// As PermissionsParser::parse_validity: get_time "%Y-%m-%dT%T", then mktime (local time).
std::time_t grant_time(const std::string& path, const Grant& grant, const tinyxml2::XMLElement* element,
                       const char* name, std::string& text) {
  if (element == nullptr || std::strcmp(element->Name(), name) != 0 || element->GetText() == nullptr)
    fail(path, "grant \"" + grant.name + "\": <validity> lacks <" + name + ">");
  text = element->GetText();
  std::tm tm{};
  std::istringstream stream(text);
  stream >> std::get_time(&tm, "%Y-%m-%dT%T");
  if (stream.fail())
    fail(path, "grant \"" + grant.name + "\": <" + name + "> \"" + text + "\" is not YYYY-MM-DDThh:mm:ss");
  return std::mktime(&tm);
}

// The grants as PermissionsParser requires them: name, then <subject_name>, then <validity>.
std::vector<Grant> read_grants(const std::string& path, const std::string& xml) {
  tinyxml2::XMLDocument document;
  std::vector<Grant> grants;
  for (const auto* node = first_element(document, path, xml, "permissions")->FirstChildElement(); node != nullptr;
       node = node->NextSiblingElement()) {
    if (std::strcmp(node->Name(), "grant") != 0 || node->Attribute("name") == nullptr)
      fail(path, "<permissions> holds something other than a <grant name=...>");
    Grant grant;
    grant.name = node->Attribute("name");
    const auto* subject = node->FirstChildElement();
    if (subject == nullptr || std::strcmp(subject->Name(), "subject_name") != 0 || subject->GetText() == nullptr)
      fail(path, "grant \"" + grant.name + "\" does not start with a <subject_name>");
    grant.subject_name = subject->GetText();
    const auto* validity = subject->NextSiblingElement();
    if (validity == nullptr || std::strcmp(validity->Name(), "validity") != 0)
      fail(path, "grant \"" + grant.name + "\": no <validity> after <subject_name>");
    const auto* not_before = validity->FirstChildElement();
    grant.not_before = grant_time(path, grant, not_before, "not_before", grant.not_before_text);
    const auto* not_after = not_before->NextSiblingElement();
    grant.not_after = grant_time(path, grant, not_after, "not_after", grant.not_after_text);
    grants.push_back(std::move(grant));
  }
  if (grants.empty()) fail(path, "<permissions> holds no <grant>");
  return grants;
}

// The subject as PKI-DH prints it (RFC 2253: most specific first, "CN=a,O=b,C=c").
std::string rfc2253_subject(X509* cert) {
  Bio bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  BUF_MEM* buffer = nullptr;
  BIO_get_mem_ptr(bio.get(), &buffer);
  return std::string(buffer->data, buffer->length);
}

// As Permissions.cpp rfc2253_string_compare: not an X.509 name comparison but a string
// one, split at every ',' with spaces (only) trimmed around each part; order and case count.
std::vector<std::string> name_parts(const std::string& name) {
  std::vector<std::string> parts;
  std::istringstream stream(name);
  for (std::string part; std::getline(stream, part, ',');) {
    const auto first = part.find_first_not_of(' ');
    parts.push_back(first == std::string::npos ? "" : part.substr(first, part.find_last_not_of(' ') - first + 1));
  }
  return parts;
}

std::string local_time(std::time_t time) {
  std::tm tm{};
  localtime_r(&time, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  return text;
}

void check_grant(const std::string& path, const std::vector<Grant>& grants, X509* cert, const std::string& cert_path,
                 std::time_t now) {
  const std::string subject = rfc2253_subject(cert);
  const Grant* matching = nullptr;
  for (const Grant& grant : grants) {
    if (name_parts(grant.subject_name) != name_parts(subject)) continue;
    if (std::difftime(now, grant.not_before) >= 0 && std::difftime(grant.not_after, now) >= 0) return;
    if (matching == nullptr) matching = &grant;
  }
  if (matching == nullptr)
    fail(path, "no grant has the <subject_name> \"" + subject + "\" of " + cert_path +
                   " (compared as written, part by part, in this order)");
  fail(path, "grant \"" + matching->name + "\" is valid from " + matching->not_before_text + " to " +
                 matching->not_after_text + ", not at " + local_time(now) + " (local time)");
}

}  // namespace

void check_credentials(const CredentialFiles& files, std::chrono::system_clock::time_point now) {
  ERR_clear_error();
  const std::time_t at = std::chrono::system_clock::to_time_t(now);
  const Authority identity_ca = load_authority(files.identity_ca, at);
  const Certificate cert = load_certificate(files.identity_cert, at);
  check_issued_by(identity_ca, files.identity_cert, cert.get());
  check_private_key(files.private_key, cert.get(), files.identity_cert);
  const Authority permissions_ca = load_authority(files.permissions_ca, at);
  tinyxml2::XMLDocument governance;
  first_element(governance, files.governance, verified_content(permissions_ca, files.governance),
                "domain_access_rules");
  const auto grants = read_grants(files.permissions, verified_content(permissions_ca, files.permissions));
  check_grant(files.permissions, grants, cert.get(), files.identity_cert, at);
}

}  // namespace ddmr::security
