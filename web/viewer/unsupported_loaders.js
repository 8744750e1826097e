// Stand-ins for three's STL and Collada loaders, which urdf-loader imports
// statically. The robots seabed serves have OBJ meshes only (scene.js loads
// them), so the import map points both imports here instead of fetching some
// 130 kB of loaders that would never run. A URDF with an .stl or .dae mesh
// gets an error naming the file instead of a silently missing link.

class UnsupportedLoader {
  constructor(format) {
    this.format = format;
  }

  load(url, onLoad, onProgress, onError) {
    const error = new Error(`${url.split('?')[0].split('/').pop()}: ${this.format} meshes are not supported by the viewer (use OBJ)`);
    if (onError) onError(error);
    else throw error;
  }
}

export class STLLoader extends UnsupportedLoader {
  constructor() {
    super('STL');
  }
}

export class ColladaLoader extends UnsupportedLoader {
  constructor() {
    super('Collada');
  }
}
