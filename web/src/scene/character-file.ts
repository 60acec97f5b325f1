/** The files a user's character can come in (a .gltf's buffers and textures may be picked with it). */
export const CHARACTER_FILE = /\.(glb|gltf|vrm)$/i;

export const isCharacterFile = (name: string): boolean => CHARACTER_FILE.test(name);
