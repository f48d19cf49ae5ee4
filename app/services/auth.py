"""API keys: ``tw_<id>_<secret>``.

The id (public, 12 hex characters) finds the row; the secret (32 random
bytes, URL-safe base64) is checked against ``sha256(salt || secret)`` with a
constant-time comparison.  The plain secret is shown once, at creation.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timedelta

from sqlalchemy import select
from sqlalchemy.orm import Session

from app.db.models import ApiKey
from app.db.types import utcnow

PREFIX = "tw_"
LAST_USED_RESOLUTION = timedelta(seconds=60)


@dataclass(frozen=True)
class NewKey:
    id: str
    name: str
    secret: str  # the full key string to give the user
    created_at: datetime


def _hash(salt: str, secret: str) -> str:
    return hashlib.sha256(bytes.fromhex(salt) + secret.encode()).hexdigest()


def create_key(session: Session, name: str) -> NewKey:
    name = name.strip()
    if not name or len(name) > 200:
        raise ValueError("key name must be 1..200 characters")
    key_id = secrets.token_hex(6)
    secret = secrets.token_urlsafe(32)
    salt = secrets.token_hex(16)
    row = ApiKey(id=key_id, name=name, salt=salt, secret_hash=_hash(salt, secret),
                 created_at=utcnow())
    session.add(row)
    session.flush()
    return NewKey(id=key_id, name=name, secret=f"{PREFIX}{key_id}_{secret}",
                  created_at=row.created_at)


def parse_key(token: str) -> tuple[str, str] | None:
    """(id, secret) of a key string, or None if it is not one."""
    token = token.strip()
    if not token.startswith(PREFIX):
        return None
    key_id, sep, secret = token[len(PREFIX):].partition("_")
    if not sep or len(key_id) != 12 or not secret:
        return None
    return key_id, secret


def verify_key(session: Session, token: str) -> ApiKey | None:
    """The active key row for ``token``, or None (unknown, wrong, revoked).
    Updates ``last_used_at`` at most once a minute."""
    parsed = parse_key(token)
    if parsed is None:
        return None
    key_id, secret = parsed
    row = session.get(ApiKey, key_id)
    if row is None:
        # Compare anyway so unknown ids take as long as wrong secrets.
        hmac.compare_digest(_hash("00" * 16, secret), "0" * 64)
        return None
    if not hmac.compare_digest(_hash(row.salt, secret), row.secret_hash):
        return None
    if row.revoked_at is not None:
        return None
    now = utcnow()
    if row.last_used_at is None or now - row.last_used_at > LAST_USED_RESOLUTION:
        row.last_used_at = now
        session.commit()
    return row


@dataclass(frozen=True)
class Caller:
    """The verified API key of a request: what routes use of it (its id, to
    scope every query to the caller's own resources), detached from any
    session so that one verification can serve several requests."""

    id: str
    name: str
    created_at: datetime | None = None
    revoked_at: None = None  # a verified caller is never revoked


class VerifiedKeyCache:
    """Keys verified in the last ``ttl`` seconds, by the SHA-256 of the whole
    token (so a wrong secret never matches an entry), per database.

    Bound on revocation: :func:`revoke_key` in this process forgets the key at
    once; a revocation made elsewhere (the CLI, another API process) is
    honoured by this process at most ``ttl`` seconds later.  Failed
    verifications are not cached: they always reach the database.
    """

    def __init__(self, clock=time.monotonic, max_entries: int = 10_000):
        self._clock = clock
        self._max = max_entries
        self._lock = threading.Lock()
        self._entries: dict[tuple[str, str], tuple[float, Caller]] = {}

    @staticmethod
    def _digest(token: str) -> str:
        return hashlib.sha256(token.encode()).hexdigest()

    def get(self, database_url: str, token: str) -> Caller | None:
        key = (database_url, self._digest(token))
        with self._lock:
            entry = self._entries.get(key)
            if entry is None:
                return None
            if entry[0] <= self._clock():
                del self._entries[key]
                return None
            return entry[1]

    def put(self, database_url: str, token: str, caller: Caller, ttl: float) -> None:
        if ttl <= 0:
            return
        with self._lock:
            if len(self._entries) >= self._max:  # many keys: start over (a miss is cheap)
                self._entries.clear()
            self._entries[(database_url, self._digest(token))] = (self._clock() + ttl, caller)

    def forget(self, key_id: str) -> None:
        with self._lock:
            for key in [k for k, (_, c) in self._entries.items() if c.id == key_id]:
                del self._entries[key]

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()


#: The process's cache of verified keys (app.api.deps.get_caller).
verified_keys = VerifiedKeyCache()


def verify_caller(session: Session, token: str) -> Caller | None:
    """:func:`verify_key`, as a detached :class:`Caller`."""
    row = verify_key(session, token)
    if row is None:
        return None
    return Caller(id=row.id, name=row.name, created_at=row.created_at)


def list_keys(session: Session) -> list[ApiKey]:
    return list(session.scalars(select(ApiKey).order_by(ApiKey.created_at)))


def revoke_key(session: Session, key_id: str) -> ApiKey:
    """Revoke; raises KeyError for an unknown id."""
    row = session.get(ApiKey, key_id)
    if row is None:
        raise KeyError(key_id)
    if row.revoked_at is None:
        row.revoked_at = utcnow()
    session.flush()
    verified_keys.forget(key_id)
    return row
