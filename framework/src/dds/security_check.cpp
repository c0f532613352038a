// `osprey check` of a secured deployment's files (docs/security.md), with OpenSSL's libcrypto:
// certificates, key, S/MIME signatures, then the signed documents' content (security_xml_text.*).
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include "osprey/dds/security.hpp"
#include "security_documents.hpp"

namespace osprey::dds {
namespace fs = std::filesystem;
namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

std::string time_text(const ASN1_TIME* t) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(bio.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

struct Checker {
  const SecurityFiles& files;
  std::vector<std::string> problems;

  void problem(const fs::path& file, const std::string& what) { problems.push_back(file.string() + ": " + what); }

  bool present(const fs::path& file, const std::string& what) {
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) return true;
    problem(file, "missing (the " + what + " of identity '" + files.name +
                      "'; make the files with scripts/osprey-dev certs GRAPH DIR, docs/security.md)");
    return false;
  }

  X509Ptr certificate(const fs::path& file, const std::string& what) {
    if (!present(file, what)) return nullptr;
    BioPtr bio(BIO_new_file(file.c_str(), "r"));
    X509Ptr cert(bio ? PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!cert) {
      problem(file, "not a PEM X.509 certificate (the " + what + "): " + openssl_error());
      return nullptr;
    }
    if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0)
      problem(file, "the " + what + " expired on " + time_text(X509_get0_notAfter(cert.get())));
    if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) > 0)
      problem(file, "the " + what + " is not valid before " + time_text(X509_get0_notBefore(cert.get())));
    return cert;
  }

  StorePtr store_of(X509* ca) {
    StorePtr store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca);
    return store;
  }

  void issued_by(X509* cert, X509* ca) {
    StorePtr store = store_of(ca);
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
    if (X509_verify_cert(ctx.get()) != 1)
      problem(files.identity_certificate, "not issued by the identity CA " + files.identity_ca.string() + " (" +
                                              X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")");
  }

  void key_matches(X509* cert) {
    if (!present(files.private_key, "private key")) return;
    BioPtr bio(BIO_new_file(files.private_key.c_str(), "r"));
    KeyPtr key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!key) {
      problem(files.private_key, "not an unencrypted PEM private key: " + openssl_error());
    } else if (cert && X509_check_private_key(cert, key.get()) != 1) {
      problem(files.private_key, "does not belong to the certificate " + files.identity_certificate.string());
      ERR_clear_error();
    }
  }

  /// The signed text of an S/MIME document signed by `ca`, or nullopt (with the problem noted).
  std::optional<std::string> signed_text(const fs::path& file, const std::string& what, X509* ca) {
    if (!present(file, what)) return std::nullopt;
    BioPtr in(BIO_new_file(file.c_str(), "r"));
    BIO* content = nullptr;
    Pkcs7Ptr p7(in ? SMIME_read_PKCS7(in.get(), &content) : nullptr);
    BioPtr content_owner(content);
    if (!p7) {
      problem(file, "not an S/MIME signed document (unsigned? sign it with openssl smime -sign): " + openssl_error());
      return std::nullopt;
    }
    if (!ca) return std::nullopt;  // the CA's own problem is reported
    StorePtr store = store_of(ca);
    BioPtr out(BIO_new(BIO_s_mem()));
    if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
      problem(file, "its signature does not verify with the permissions CA " + files.permissions_ca.string() +
                        " (tampered with, or signed by another CA): " + openssl_error());
      return std::nullopt;
    }
    char* data = nullptr;
    const long n = BIO_get_mem_data(out.get(), &data);
    return std::string(data, static_cast<std::size_t>(n));
  }
};

std::string subject_rfc2253(X509* cert) {
  BioPtr bio(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

}  // namespace

std::vector<std::string> check_identity(const SecurityFiles& files, const IdentityNeeds& needs) {
  Checker c{files, {}};
  const X509Ptr id_ca = c.certificate(files.identity_ca, "identity CA");
  const X509Ptr perm_ca = c.certificate(files.permissions_ca, "permissions CA");
  const X509Ptr cert = c.certificate(files.identity_certificate, "identity certificate");
  if (cert && id_ca) c.issued_by(cert.get(), id_ca.get());
  c.key_matches(cert.get());
  if (auto text = c.signed_text(files.governance, "governance document", perm_ca.get()))
    for (const std::string& p : check_governance(*text, needs)) c.problem(files.governance, p);
  if (auto text = c.signed_text(files.permissions, "permissions document", perm_ca.get()); text && cert)
    for (const std::string& p : check_permissions(*text, subject_rfc2253(cert.get()), needs))
      c.problem(files.permissions, p);
  return c.problems;
}

}  // namespace osprey::dds
