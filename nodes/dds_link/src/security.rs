//! The content checks of an SROS2 enclave before a secured participant is made from it.
//!
//! rustdds's security plugins refuse a bad enclave too, but at participant creation and
//! with an error that names neither the file nor the reason (an expired certificate and a
//! certificate from another CA both come out as a failed authentication set-up). These
//! checks run first and name both, so a user's "exit 2" says what to fix: the identity
//! certificate is valid now, signed by `identity_ca.cert.pem` and matches `key.pem`; the
//! governance and permissions documents are S/MIME signed by `permissions_ca.cert.pem` (DDS
//! Security 1.1, 9.4.1.2–3); the permissions grant the certificate's subject (9.4.1.3).
//! OpenSSL is the library rustdds's plugins use, so both read the files alike.

use node_runtime::security::SecurityError;
use openssl::pkcs7::{Pkcs7, Pkcs7Flags};
use openssl::stack::Stack;
use openssl::x509::store::X509StoreBuilder;
use openssl::x509::X509;
use std::path::Path;

/// The enclave being checked: its name and directory, for errors naming a file of it.
struct Enclave<'a> {
    name: &'a str,
    dir: &'a Path,
}

impl Enclave<'_> {
    fn bad(&self, file: &str, reason: impl Into<String>) -> SecurityError {
        SecurityError::BadFile {
            enclave: self.name.to_string(),
            file: self.dir.join(file),
            reason: reason.into(),
        }
    }

    fn read(&self, file: &str) -> Result<Vec<u8>, SecurityError> {
        std::fs::read(self.dir.join(file)).map_err(|e| self.bad(file, e.to_string()))
    }

    fn certificate(&self, file: &str) -> Result<X509, SecurityError> {
        X509::from_pem(&self.read(file)?)
            .map_err(|e| self.bad(file, format!("not a PEM X.509 certificate ({e})")))
    }

    /// The signed content of the S/MIME document `file`, when `ca` signed it.
    fn signed_content(&self, file: &str, ca: &X509) -> Result<Vec<u8>, SecurityError> {
        let raw = self.read(file)?;
        let (p7, content) = Pkcs7::from_smime(&raw)
            .map_err(|e| self.bad(file, format!("not an S/MIME signed document ({e})")))?;
        let mut store = X509StoreBuilder::new().map_err(|e| self.bad(file, e.to_string()))?;
        store
            .add_cert(ca.clone())
            .map_err(|e| self.bad(file, e.to_string()))?;
        let store = store.build();
        let certs = Stack::new().map_err(|e| self.bad(file, e.to_string()))?;
        let mut out = Vec::new();
        // The signer is the permissions CA itself (as sros2 signs): it verifies as its own
        // chain.
        p7.verify(
            &certs,
            &store,
            content.as_deref(),
            Some(&mut out),
            Pkcs7Flags::empty(),
        )
        .map_err(|e| {
            self.bad(
                file,
                format!("its signature does not verify with permissions_ca.cert.pem (tampered with, or signed by another CA): {e}"),
            )
        })?;
        Ok(out)
    }
}

/// A distinguished name's attributes, as (short name, value).
fn attributes(name: &openssl::x509::X509NameRef) -> Vec<(String, String)> {
    name.entries()
        .map(|e| {
            let key = e.object().nid().short_name().unwrap_or("?").to_string();
            let value = e.data().to_string().unwrap_or_default();
            (key, value)
        })
        .collect()
}

fn show(name: &openssl::x509::X509NameRef) -> String {
    attributes(name)
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Checks the enclave `enclave` in `dir` as described in the module doc.
pub fn check_enclave(enclave: &str, dir: &Path) -> Result<(), SecurityError> {
    let e = Enclave { name: enclave, dir };
    let identity_ca = e.certificate("identity_ca.cert.pem")?;
    let permissions_ca = e.certificate("permissions_ca.cert.pem")?;
    let cert = e.certificate("cert.pem")?;
    let now =
        openssl::asn1::Asn1Time::days_from_now(0).map_err(|x| e.bad("cert.pem", x.to_string()))?;
    if cert.not_after() < now {
        let reason = format!("the certificate expired on {}", cert.not_after());
        return Err(e.bad("cert.pem", reason));
    }
    if cert.not_before() > now {
        let reason = format!("the certificate is not valid before {}", cert.not_before());
        return Err(e.bad("cert.pem", reason));
    }
    let ca_key = identity_ca
        .public_key()
        .map_err(|x| e.bad("identity_ca.cert.pem", x.to_string()))?;
    if !cert.verify(&ca_key).unwrap_or(false) {
        let reason = format!(
            "the certificate (issuer {}) is not signed by the identity CA {} of identity_ca.cert.pem",
            show(cert.issuer_name()),
            show(identity_ca.subject_name())
        );
        return Err(e.bad("cert.pem", reason));
    }
    let key = openssl::pkey::PKey::private_key_from_pem(&e.read("key.pem")?).map_err(|x| {
        e.bad(
            "key.pem",
            format!("not an unencrypted PEM private key ({x})"),
        )
    })?;
    let cert_key = cert
        .public_key()
        .map_err(|x| e.bad("cert.pem", x.to_string()))?;
    if !key.public_eq(&cert_key) {
        return Err(e.bad("key.pem", "the private key does not belong to cert.pem"));
    }
    e.signed_content("governance.p7s", &permissions_ca)?;
    let permissions = e.signed_content("permissions.p7s", &permissions_ca)?;
    if !grants(&String::from_utf8_lossy(&permissions), &cert) {
        let reason = format!(
            "no grant for the certificate's subject {}",
            show(cert.subject_name())
        );
        return Err(e.bad("permissions.p7s", reason));
    }
    Ok(())
}

/// True when some `<subject_name>` of the permissions names the certificate's subject
/// (compared attribute by attribute, in any order and spacing, as distinguished names are).
fn grants(permissions_xml: &str, cert: &X509) -> bool {
    let mut want = attributes(cert.subject_name());
    want.sort();
    permissions_xml
        .split("<subject_name>")
        .skip(1)
        .filter_map(|s| s.split("</subject_name>").next())
        .any(|dn| {
            let mut have: Vec<(String, String)> = dn
                .split(',')
                .filter_map(|kv| kv.split_once('='))
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
                .collect();
            have.sort();
            have == want
        })
}
