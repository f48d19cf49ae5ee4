"""Authentication, ownership and the per-key limit."""

from __future__ import annotations

from app.db.models import ApiKey
from app.db.session import session_scope
from app.services import auth


def test_no_key_is_401_problem(sqlite_api):
    r = sqlite_api.client.get("/v1/jobs")
    assert r.status_code == 401
    assert r.headers["content-type"] == "application/problem+json"
    assert r.json()["type"] == "/problems/unauthorized"
    assert "www-authenticate" in r.headers


def test_wrong_and_malformed_keys_are_401(sqlite_api):
    good = sqlite_api.key
    key_id = good.split("_")[1]
    for bad in ("nonsense", f"tw_{key_id}_wrongsecret", "tw_000000000000_x", good + "x"):
        assert sqlite_api.client.get("/v1/jobs", headers={"X-API-Key": bad}).status_code == 401


def test_bearer_token_is_accepted(sqlite_api):
    r = sqlite_api.client.get("/v1/jobs", headers={"Authorization": f"Bearer {sqlite_api.key}"})
    assert r.status_code == 200


def test_revoked_key_is_401(sqlite_api):
    key = sqlite_api.new_key("to-revoke")
    assert sqlite_api.get("/v1/jobs", key=key).status_code == 200
    with session_scope(sqlite_api.settings.database_url) as session:
        auth.revoke_key(session, auth.parse_key(key)[0])
    assert sqlite_api.get("/v1/jobs", key=key).status_code == 401


def test_another_keys_job_is_404_everywhere(api):
    job = api.submit("test_sleep", {})
    other = api.new_key("other")
    for path in ("", "/result", "/outputs", "/outputs/summary"):
        r = api.get(f"/v1/jobs/{job['id']}{path}", key=other)
        assert r.status_code == 404, path
    assert api.post(f"/v1/jobs/{job['id']}/cancel", key=other).status_code == 404
    assert api.get("/v1/jobs", key=other).json()["items"] == []
    assert api.job(job["id"])["status"] == "queued"  # the owner's job is untouched


def test_active_job_limit_is_429_with_retry_after(sqlite_settings):
    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.services.dispatch import NullDispatcher
    from tw_fixtures import create_key

    settings = sqlite_settings.model_copy(update={"max_active_jobs_per_key": 2,
                                                  "rate_limit_retry_after": 7})
    app = create_app(settings, dispatcher=NullDispatcher(), run_reconciler=False)
    with TestClient(app) as client:
        key, other = create_key(settings), create_key(settings, "other")
        h = {"X-API-Key": key}
        ids = [client.post("/v1/jobs", json={"kind": "test_sleep", "scenario": {"label": str(i)}},
                           headers=h).json()["id"] for i in range(2)]
        r = client.post("/v1/jobs", json={"kind": "test_sleep", "scenario": {}}, headers=h)
        assert r.status_code == 429 and r.headers["retry-after"] == "7"
        assert r.json()["type"] == "/problems/too-many-jobs"
        # the limit is per key
        assert client.post("/v1/jobs", json={"kind": "test_sleep", "scenario": {}},
                           headers={"X-API-Key": other}).status_code == 202
        # a finished job frees a slot
        client.post(f"/v1/jobs/{ids[0]}/cancel", headers=h)
        assert client.post("/v1/jobs", json={"kind": "test_sleep", "scenario": {}},
                           headers=h).status_code == 202


def test_secrets_are_stored_salted_and_hashed_only(sqlite_settings):
    with session_scope(sqlite_settings.database_url) as session:
        a = auth.create_key(session, "a")
        b = auth.create_key(session, "b")
    with session_scope(sqlite_settings.database_url) as session:
        rows = {r.id: r for r in session.query(ApiKey).all()}
        for new in (a, b):
            row = rows[new.id]
            secret = new.secret.split("_", 2)[2]
            assert secret not in (row.secret_hash, row.salt) and new.secret not in row.secret_hash
            assert len(row.secret_hash) == 64
        assert rows[a.id].salt != rows[b.id].salt
        assert auth.verify_key(session, a.secret).id == a.id
        assert auth.verify_key(session, a.secret[:-1]) is None


def test_parse_key():
    assert auth.parse_key("tw_0123456789ab_secret") == ("0123456789ab", "secret")
    for bad in ("", "tw_", "tw_short_x", "xx_0123456789ab_s", "tw_0123456789ab_"):
        assert auth.parse_key(bad) is None


def _revoke_behind_the_api(settings, token: str) -> None:
    """Revoke as another process would (the CLI, a second API process): in the
    database only, without this process's revoke_key."""
    from sqlalchemy import update

    from app.db.types import utcnow

    with session_scope(settings.database_url) as session:
        session.execute(update(ApiKey).where(ApiKey.id == auth.parse_key(token)[0])
                        .values(revoked_at=utcnow()))


def test_key_revoked_elsewhere_is_refused_once_its_cache_entry_expires(sqlite_api,
                                                                      monkeypatch):
    now = [1000.0]
    monkeypatch.setattr(auth, "verified_keys", auth.VerifiedKeyCache(clock=lambda: now[0]))
    import app.api.deps as deps

    monkeypatch.setattr(deps, "verified_keys", auth.verified_keys)
    ttl = sqlite_api.settings.api_key_cache_seconds
    assert ttl > 0
    key = sqlite_api.new_key("revoked-elsewhere")
    assert sqlite_api.get("/v1/jobs", key=key).status_code == 200
    _revoke_behind_the_api(sqlite_api.settings, key)
    now[0] += ttl * 0.5  # within the stated bound the cached verification may still serve
    assert sqlite_api.get("/v1/jobs", key=key).status_code == 200
    now[0] += ttl * 0.5 + 1e-3  # past it: the database is asked again
    assert sqlite_api.get("/v1/jobs", key=key).status_code == 401
    # and a refusal is not cached: every later request is checked again
    assert sqlite_api.get("/v1/jobs", key=key).status_code == 401


def test_no_key_cache_means_revocation_elsewhere_acts_at_once(sqlite_settings):
    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.services.dispatch import NullDispatcher
    from tw_fixtures import create_key

    settings = sqlite_settings.model_copy(update={"api_key_cache_seconds": 0.0})
    app = create_app(settings, dispatcher=NullDispatcher(), run_reconciler=False)
    key = create_key(settings, "uncached")
    with TestClient(app) as client:
        assert client.get("/v1/jobs", headers={"X-API-Key": key}).status_code == 200
        _revoke_behind_the_api(settings, key)
        assert client.get("/v1/jobs", headers={"X-API-Key": key}).status_code == 401


def test_a_cached_key_does_not_admit_a_wrong_secret(sqlite_api):
    assert sqlite_api.get("/v1/jobs").status_code == 200  # cached now
    key_id, secret = auth.parse_key(sqlite_api.key)
    wrong = f"tw_{key_id}_{secret[:-1]}{'A' if secret[-1] != 'A' else 'B'}"
    assert sqlite_api.get("/v1/jobs", key=wrong).status_code == 401
