//! The rules the use cases of every versioned resource share (patients, sessions, profiles):
//! a change names the version it expects ([`Expected`], HTTP's `If-Match`) and is refused as
//! stale when the resource is at another; a resource deleted, or under something deleted, is
//! gone, one never there is missing ([`Refusal`]); every change writes its audit row in its
//! own transaction, which also holds the read it was made from, so no other write comes
//! between the version checked and the version written.

use std::convert::Infallible;

use crate::store::{
    AuditAction, Caller, Change, Child, ClinicId, Cursor, Lookup, Page, Store, StoreError, Tx,
    Versioned, Writable,
};

/// A resource whose use cases are these: the actions its changes are audited as.
pub trait Audited: Writable {
    const CREATED: AuditAction;
    const UPDATED: AuditAction;
    const DELETED: AuditAction;
}

/// Implements [`Audited`] for `$row` with the actions `$created`, `$updated`, `$deleted`.
macro_rules! audited {
    ($row:ty: $created:ident, $updated:ident, $deleted:ident) => {
        impl crate::service::versioned::Audited for $row {
            const CREATED: AuditAction = AuditAction::$created;
            const UPDATED: AuditAction = AuditAction::$updated;
            const DELETED: AuditAction = AuditAction::$deleted;
        }
    };
}
pub(super) use audited;

/// The versions a change accepts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Expected {
    /// Whatever version the resource is at.
    Any,
    /// One of these (none: no version is accepted).
    OneOf(Vec<i64>),
}

impl Expected {
    pub fn admits(&self, version: i64) -> bool {
        match self {
            Expected::Any => true,
            Expected::OneOf(versions) => versions.contains(&version),
        }
    }
}

/// Why a use case on a versioned resource did not do what it was asked; `E` is the error of
/// the change the adapter made (its validation).
#[derive(Debug)]
pub enum Refusal<E = Infallible> {
    /// No such resource (named): never there, or in another clinic.
    Missing(&'static str),
    /// The resource (named) is deleted, or what it is under.
    Gone(&'static str),
    /// The resource is at a version the change does not accept.
    Stale,
    /// The change made of the resource is refused.
    Invalid(E),
    /// A fault of ours: a stored value that does not read.
    Internal(String),
    /// A unique rule broken (`StoreError::Conflict`), or the database failed.
    Store(StoreError),
}

impl<E> From<StoreError> for Refusal<E> {
    fn from(e: StoreError) -> Refusal<E> {
        Refusal::Store(e)
    }
}

/// The row, or the refusal that names `what`.
pub fn found<T, E>(lookup: Lookup<T>, what: &'static str) -> Result<T, Refusal<E>> {
    match lookup {
        Lookup::Found(row) => Ok(row),
        Lookup::Gone => Err(Refusal::Gone(what)),
        Lookup::Missing => Err(Refusal::Missing(what)),
    }
}

fn changed<T, E>(change: Change<T>, what: &'static str) -> Result<T, Refusal<E>> {
    match change {
        Change::Done(row) => Ok(row),
        Change::Stale => Err(Refusal::Stale),
        Change::Gone => Err(Refusal::Gone(what)),
        Change::Missing => Err(Refusal::Missing(what)),
    }
}

/// The resource `id` as committed.
pub async fn get<T: Versioned>(store: &Store, clinic: &ClinicId, id: &str) -> Result<T, Refusal> {
    found(store.find(clinic, id).await?, T::WHAT)
}

/// A page of the rows `T` under the parent `P` named `parent_id`, which must be there and not
/// deleted.
pub async fn children<T: Child, P: Versioned>(
    store: &Store,
    clinic: &ClinicId,
    parent_id: &str,
    limit: u32,
    after: Option<&Cursor>,
) -> Result<Page<T>, Refusal> {
    found(store.presence::<P>(clinic, parent_id).await?, P::WHAT)?;
    Ok(store.children(clinic, parent_id, limit, after).await?)
}

/// A new resource of the clinic, with its audit row.
pub async fn create<T: Audited>(
    store: &Store,
    clinic: &ClinicId,
    data: &T::Data,
    caller: &Caller,
) -> Result<T, Refusal> {
    let mut tx = store.begin().await?;
    let row = tx.insert::<T>(clinic, None, data).await?;
    let row = row.ok_or_else(|| Refusal::Internal(format!("a {} was not stored", T::WHAT)))?;
    commit_audited(tx, clinic, row, T::CREATED, caller).await
}

/// A new resource under the parent `P` named `parent_id`, which must be there and not
/// deleted before the data is made (`make`: the adapter's validation), with its audit row.
pub async fn create_under<T: Audited, P: Versioned, E>(
    store: &Store,
    clinic: &ClinicId,
    parent_id: &str,
    make: impl FnOnce() -> Result<T::Data, E>,
    caller: &Caller,
) -> Result<T, Refusal<E>> {
    let mut tx = store.begin().await?;
    found(tx.presence::<P>(clinic, parent_id).await?, P::WHAT)?;
    let data = make().map_err(Refusal::Invalid)?;
    // The parent was present in this same transaction.
    let row = tx.insert::<T>(clinic, Some(parent_id), &data).await?;
    let row = row.ok_or(Refusal::Gone(P::WHAT))?;
    commit_audited(tx, clinic, row, T::CREATED, caller).await
}

/// Changes the resource `id`: its current row, if at a version `expected` accepts, becomes
/// the new data (`apply`: the adapter's change and validation), stored with its audit row.
pub async fn update<T: Audited, E>(
    store: &Store,
    clinic: &ClinicId,
    id: &str,
    expected: &Expected,
    apply: impl FnOnce(T) -> Result<T::Data, E>,
    caller: &Caller,
) -> Result<T, Refusal<E>> {
    let apply = |current| apply(current).map_err(Refusal::Invalid);
    update_with(store, clinic, id, expected, apply, caller).await
}

/// [`update`], with `apply` refusing in the use case's own terms.
pub(super) async fn update_with<T: Audited, E>(
    store: &Store,
    clinic: &ClinicId,
    id: &str,
    expected: &Expected,
    apply: impl FnOnce(T) -> Result<T::Data, Refusal<E>>,
    caller: &Caller,
) -> Result<T, Refusal<E>> {
    let mut tx = store.begin().await?;
    let current: T = current(&mut tx, clinic, id, expected).await?;
    let version = current.version();
    let data = apply(current)?;
    let row = changed(tx.update::<T>(clinic, id, version, &data).await?, T::WHAT)?;
    commit_audited(tx, clinic, row, T::UPDATED, caller).await
}

/// Deletes the resource `id` (soft: it and what is under it are gone afterwards) if it is at
/// a version `expected` accepts, with its audit row.
pub async fn delete<T: Audited>(
    store: &Store,
    clinic: &ClinicId,
    id: &str,
    expected: &Expected,
    caller: &Caller,
) -> Result<(), Refusal> {
    let mut tx = store.begin().await?;
    let version = current::<T, Infallible>(&mut tx, clinic, id, expected)
        .await?
        .version();
    changed(tx.delete::<T>(clinic, id, Some(version)).await?, T::WHAT)?;
    tx.audit(&caller.change(clinic, T::DELETED, id)).await?;
    tx.commit().await?;
    Ok(())
}

/// The row `id` in `tx`, refused unless it is there at a version `expected` accepts.
async fn current<T: Writable, E>(
    tx: &mut Tx,
    clinic: &ClinicId,
    id: &str,
    expected: &Expected,
) -> Result<T, Refusal<E>> {
    let current: T = found(tx.find(clinic, id).await?, T::WHAT)?;
    if expected.admits(current.version()) {
        Ok(current)
    } else {
        Err(Refusal::Stale)
    }
}

/// Writes `row`'s audit row (`action`) and commits.
async fn commit_audited<T: Writable, E>(
    mut tx: Tx,
    clinic: &ClinicId,
    row: T,
    action: AuditAction,
    caller: &Caller,
) -> Result<T, Refusal<E>> {
    tx.audit(&caller.change(clinic, action, row.id())).await?;
    tx.commit().await?;
    Ok(row)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::{Patient, PatientData};

    fn caller() -> Caller {
        Caller {
            actor: "user:u1".into(),
            actor_name: None,
            request_id: None,
            client: None,
        }
    }

    /// The read a change is made from and its write are one transaction: changes that name no
    /// version all apply, none lost; one that names an old version is refused, changing nothing.
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn changes_without_a_version_all_apply_and_a_stale_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(&dir.path().join("exofit.db")).await.unwrap();
        let clinic = ClinicId::default_clinic();
        let data = PatientData {
            identifier: "P-1".into(),
            ..PatientData::default()
        };
        let patient: Patient = create(&store, &clinic, &data, &caller()).await.unwrap();
        let changes = (0..8).map(|i| {
            let (store, clinic, id) = (store.clone(), clinic.clone(), patient.id.clone());
            tokio::spawn(async move {
                let append = |p: Patient| {
                    let notes = format!("{}{i}", p.data.notes.unwrap_or_default());
                    Ok::<_, Infallible>(PatientData {
                        notes: Some(notes),
                        ..p.data
                    })
                };
                update(&store, &clinic, &id, &Expected::Any, append, &caller()).await
            })
        });
        for change in changes.collect::<Vec<_>>() {
            change.await.unwrap().unwrap();
        }
        let now: Patient = get(&store, &clinic, &patient.id).await.unwrap();
        assert_eq!(now.version, 9);
        let mut digits: Vec<char> = now.data.notes.clone().unwrap().chars().collect();
        digits.sort();
        assert_eq!(digits, ['0', '1', '2', '3', '4', '5', '6', '7']);

        let old = Expected::OneOf(vec![1, 8]);
        let keep = |p: Patient| Ok::<_, Infallible>(p.data);
        let stale = update(&store, &clinic, &patient.id, &old, keep, &caller()).await;
        assert!(matches!(stale, Err(Refusal::Stale)), "{stale:?}");
        let stale = delete::<Patient>(&store, &clinic, &patient.id, &old, &caller()).await;
        assert!(matches!(stale, Err(Refusal::Stale)), "{stale:?}");
        let same: Patient = get(&store, &clinic, &patient.id).await.unwrap();
        assert_eq!(same, now);

        let current = Expected::OneOf(vec![9]);
        delete::<Patient>(&store, &clinic, &patient.id, &current, &caller())
            .await
            .unwrap();
        let gone = get::<Patient>(&store, &clinic, &patient.id).await;
        assert!(matches!(gone, Err(Refusal::Gone("patient"))), "{gone:?}");
        let missing = get::<Patient>(&store, &clinic, "no-such-id").await;
        assert!(
            matches!(missing, Err(Refusal::Missing("patient"))),
            "{missing:?}"
        );
    }
}
