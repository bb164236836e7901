/** Ids of document items: 1–64 characters from `A–Z a–z 0–9 _ - .`, random so that two
 * clients never collide. */

const ALPHABET = "abcdefghijklmnopqrstuvwxyz0123456789";
export const ID_PATTERN = /^[A-Za-z0-9_.-]{1,64}$/;

/** A new random id, `prefix` + 10 random characters (about 52 bits). */
export function newId(prefix = "n"): string {
  const bytes = new Uint8Array(10);
  crypto.getRandomValues(bytes);
  let out = prefix;
  for (const b of bytes) out += ALPHABET[b % ALPHABET.length];
  return out;
}

export function isId(value: unknown): value is string {
  return typeof value === "string" && ID_PATTERN.test(value);
}
